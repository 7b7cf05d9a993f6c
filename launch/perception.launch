<launch>
  <!-- Tabletop perception: any PointCloud2 + /tf -> /iropro/detect, /iropro/landmarks, markers.
       roslaunch iropro_baxter perception.launch [cloud_topic:=...] [config:=FILE.yaml] -->
  <arg name="cloud_topic" default="/camera/depth_registered/points"/>
  <arg name="target_frame" default="base"/>
  <arg name="trigger_service" default="/camera/render"/>  <!-- emulator's render-now; '' for a real Kinect -->
  <arg name="timeout" default="5.0"/>
  <arg name="config" default=""/>                          <!-- YAML of PerceptionConfig fields -->
  <arg name="self_filter" default="true"/>                 <!-- remove the arms' own points (/robot/joint_states) -->
  <node pkg="iropro_baxter" type="perception" name="perception" output="screen">
    <!-- one BLAS thread: the pipeline's matrices are small (N x 3), and OpenBLAS's idle threads
         spin on the cores the simulator and the product need (-25% of this node's CPU) -->
    <env name="OPENBLAS_NUM_THREADS" value="1"/>
    <param name="cloud_topic" value="$(arg cloud_topic)"/>
    <param name="target_frame" value="$(arg target_frame)"/>
    <param name="trigger_service" value="$(arg trigger_service)"/>
    <param name="timeout" value="$(arg timeout)"/>
    <param name="config" value="$(arg config)"/>
    <param name="self_filter" value="$(arg self_filter)"/>
  </node>
</launch>

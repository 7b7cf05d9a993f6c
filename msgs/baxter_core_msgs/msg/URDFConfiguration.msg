time time
string link
string joint
string urdf

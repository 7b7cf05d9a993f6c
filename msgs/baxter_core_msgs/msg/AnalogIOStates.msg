string[] names
AnalogIOState[] states

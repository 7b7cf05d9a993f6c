string[] names
DigitalIOState[] states

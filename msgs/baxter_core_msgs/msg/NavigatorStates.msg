string[] names
NavigatorState[] states

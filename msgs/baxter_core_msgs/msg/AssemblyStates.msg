string[] names
AssemblyState[] states

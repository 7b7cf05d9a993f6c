string name
string requirements
string[] types
string[] constants
string[] predicates
PDDLAction[] actions
string[] functions

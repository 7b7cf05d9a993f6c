string name
string parameters
string precondition
string effect
string on_condition
string action_duration

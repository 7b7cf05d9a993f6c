string action
string[] args
string start_time
string action_duration

# A ground atom that holds, e.g. predicate "on", args ["obj1", "posA"].
string predicate
string[] args

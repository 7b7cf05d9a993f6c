string name
string domain
PDDLObject[] objects
string[] initial
string goal
string metric

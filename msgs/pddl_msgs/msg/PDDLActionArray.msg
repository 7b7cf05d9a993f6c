PDDLAction[] actions

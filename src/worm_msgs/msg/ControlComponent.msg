# One named term of a control law, per joint (e.g. 'p', 'i', 'd', 's', 'equivalent', 'switching').

string name
# Value of the term per joint, in the order of ControllerState.name [rad or N·m].
float64[] values

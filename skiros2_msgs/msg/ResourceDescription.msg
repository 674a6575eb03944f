string type
string name
Param[] params

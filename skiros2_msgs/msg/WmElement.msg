string id
string type
string label
Property[] properties
Relation[] relations

string type
string label
string subject
string predicate
string object
bool state

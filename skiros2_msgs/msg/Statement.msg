Relation relation
bool value

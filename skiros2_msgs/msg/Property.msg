string key
string dataValue
string dataType

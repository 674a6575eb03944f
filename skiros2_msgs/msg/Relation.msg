string subjectId
string predicate
string objectId

# A perceived world state: typed objects (positions included), the atoms that hold (closed
# world), and the landmarks they were computed from.
Header header
string[] object_names
string[] object_types
Atom[] atoms
Landmark[] landmarks

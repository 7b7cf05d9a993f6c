Header header
Landmark[] landmarks

// A firmware-style translation unit built without CMake: `-I include` plus Eigen, no
// exceptions, no RTTI. It must compile and run with nothing but the headers.
#include "../consumer_main.cpp"

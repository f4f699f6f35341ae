// placeholder until the las reader lands (being written now)
#include "sylva/io/las.hpp"

// placeholder until the pcd reader lands (being written now)
#include "sylva/io/pcd.hpp"

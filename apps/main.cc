// The pif binary: a thin main over the command library.
#include <iostream>

#include "apps/command.h"

int main(int argc, char** argv) { return pif::RunPif(argc, argv, std::cout, std::cerr); }

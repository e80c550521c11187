// tribosim's entry point: the command line lives in app/cli.cpp.
#include "app/cli.hpp"

int main(int argc, char** argv) { return tribo::app::main(argc, argv); }

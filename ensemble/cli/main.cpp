#include "ensemble/cli/app.hpp"

int main(int argc, char** argv) { return sdem::cli::run(argc, argv); }

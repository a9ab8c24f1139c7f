// twisterforge-bench: the bench of `twisterforge bench` (Kernels/Tools/Bench.h) as a program of
// its own, for builds without ParaView. Same flags, same output line.
#include "Tools/Bench.h"
#include "Tools/Flags.h"

#include <exception>
#include <iostream>

int main(int argc, char *argv[]) {
  tf::tools::BenchOptions options;
  CLI::App app;
  app.name("twisterforge-bench");
  tf::tools::addBenchFlags(app, options, "twisterforge-bench");
  const int status = tf::tools::parseCommandLine(app, argc, argv);
  if (status >= 0)
    return status;
  try {
    return tf::tools::runBench(options);
  } catch (const std::exception &e) {
    std::cerr << "twisterforge-bench: error: " << e.what() << "\n";
    return 1;
  }
}

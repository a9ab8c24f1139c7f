// twisterforge-bench: `twisterforge bench` (Filters/CommandLine/Bench.cxx) as a program of its
// own, for builds without ParaView. Same flags, same output line.
#include <string>
#include <vector>

int twisterforgeBench(const std::vector<std::string> &args);

int main(int argc, char *argv[]) {
  std::vector<std::string> args{"bench"};
  args.insert(args.end(), argv + 1, argv + argc);
  return twisterforgeBench(args);
}

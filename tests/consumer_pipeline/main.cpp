// consumer_pipeline FILE.prm OUT CACHE: the ci chain of FILE.prm through rubblequake::pipeline,
// result.json's text on stdout (compare.cmake compares it with `rubblequake run --preset ci`).
#include <cstdio>
#include <exception>
#include <iostream>

#include <rubblequake/pipeline/pipeline.h>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: consumer_pipeline FILE.prm OUT CACHE\n");
    return 2;
  }
  try {
    rubblequake::pipeline::RunOptions o;
    o.parameters_file = argv[1];
    o.preset = "ci";
    o.out = argv[2];
    o.cache = argv[3];
    o.bed_cache = false;
    o.figures = false;
    const rubblequake::pipeline::RunOutcome r = rubblequake::pipeline::run(o);
    std::cout << r.result_json << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer_pipeline: %s\n", e.what());
    return 1;
  }
}

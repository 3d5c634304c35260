// main() for the uvs benchmarks: the console report, then for every benchmark
// named "<group>/uvs" the ratio of each "<group>/<peer>" time to it
// (> 1: uvs is faster). Medians are used when --benchmark_repetitions is set.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace {

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      std::string name = r.run_name.str();
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name != "median") continue;
        medians_[name] = r.GetAdjustedRealTime();
      } else {
        plain_[name] = r.GetAdjustedRealTime();  // last repetition if no aggregate
      }
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    auto time = [&](const std::string& n) {
      auto m = medians_.find(n);
      return m != medians_.end() ? m->second : plain_.at(n);
    };
    std::map<std::string, double> all = plain_;
    for (auto& kv : medians_) all[kv.first] = kv.second;
    std::printf("\n%-44s %12s %12s %10s\n", "comparison (same units)", "uvs", "peer", "peer/uvs");
    for (const auto& kv : all) {
      const std::string& name = kv.first;
      const auto slash = name.find("/uvs");
      if (slash == std::string::npos) continue;
      const std::string group = name.substr(0, slash), suffix = name.substr(slash + 4);
      for (const auto& other : all) {
        const std::string& o = other.first;
        if (o == name || o.rfind(group + "/", 0) != 0) continue;
        const std::string rest = o.substr(group.size() + 1);
        if (rest.rfind("uvs", 0) == 0) continue;
        const auto s2 = rest.find('/');
        if ((s2 == std::string::npos ? std::string() : rest.substr(s2)) != suffix) continue;
        std::printf("%-44s %12.4g %12.4g %10.2f\n", (group + suffix + " vs " + rest.substr(0, s2)).c_str(),
                    time(name), time(o), time(o) / time(name));
      }
    }
  }

 private:
  std::map<std::string, double> plain_, medians_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

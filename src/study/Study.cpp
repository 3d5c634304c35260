#include "uvs/study/Study.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <sstream>
#include <thread>

#include "uvs/common/Error.h"
#include "uvs/report/Plot.h"
#include "uvs/report/RunFolder.h"

namespace uvs::study {

void StudyPlan::validate() const {
  if (trials < 1 || trials > 10000000) throw common::InputError("--trials: must be in [1, 10000000] (got " + std::to_string(trials) + ")");
  if (jobs < 0 || jobs > 1024) throw common::InputError("--jobs: must be in [0, 1024] (0: every core; got " + std::to_string(jobs) + ")");
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count)
    throw common::InputError("--shard: must be I/K with 0 <= I < K (got " + std::to_string(shard_index) + "/" +
                     std::to_string(shard_count) + ")");
}

void StudyPlan::parseShard(const std::string& text) {
  int i = -1, k = -1;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d %c %d %c", &i, &slash, &k, &extra) != 3 || slash != '/')
    throw common::InputError("--shard: must be I/K, e.g. 0/4 (got \"" + text + "\")");
  shard_index = i;
  shard_count = k;
  validate();
}

std::uint64_t trialSeed(std::uint64_t study_seed, int trial) {
  // splitmix64 of the study seed advanced by the trial index: independent, well-mixed streams.
  std::uint64_t z = study_seed + 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(trial) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::vector<int> shardTrials(const StudyPlan& plan) {
  std::vector<int> t;
  for (int i = plan.shard_index; i < plan.trials; i += plan.shard_count) t.push_back(i);
  return t;
}

namespace {

// Runs body for the given slots of the plan's shard on its threads; after(slot) runs serialised after each.
void runSlots(const StudyPlan& plan, const std::vector<int>& trials, const std::vector<std::size_t>& slots,
              const TrialBody& body, const std::function<void(std::size_t)>& after) {
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  const int jobs = std::max(1, std::min<int>(plan.jobs > 0 ? plan.jobs : cores, static_cast<int>(slots.size())));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::exception_ptr error;
  auto work = [&]() {
    for (std::size_t i; !stop && (i = next++) < slots.size();) {
      const std::size_t slot = slots[i];
      try {
        body(slot, trials[slot], trialSeed(plan.seed, trials[slot]));
        std::lock_guard<std::mutex> lock(mutex);
        if (after) after(slot);  // a finished trial is journalled even when another has failed
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

void forEachTrial(const StudyPlan& plan, const TrialBody& body, const ProgressFn& progress) {
  plan.validate();
  const std::vector<int> trials = shardTrials(plan);
  std::vector<std::size_t> slots(trials.size());
  for (std::size_t i = 0; i < slots.size(); ++i) slots[i] = i;
  Progress p{0, static_cast<int>(trials.size()), 0};
  if (progress) progress(p);
  runSlots(plan, trials, slots, body, [&](std::size_t) {
    ++p.done;
    if (progress) progress(p);
  });
}


const char* toString(Outcome o) {
  switch (o) {
    case Outcome::reached: return "reached";
    case Outcome::declined: return "declined";
    case Outcome::failed: return "failed";
  }
  return "unknown";
}

namespace {

std::string number(double v) {
  if (std::isnan(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// A CSV cell: no commas or line breaks.
std::string cell(std::string s) {
  for (char& c : s)
    if (c == ',' || c == '\n' || c == '\r') c = ';';
  return s;
}

nlohmann::json rateJson(const Rate& r) { return {{"count", r.k}, {"of", r.n}, {"rate", r.rate}, {"ci95", {r.lo, r.hi}}}; }

using common::median;

nlohmann::json finiteOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

bool hasVariants(const StudyTable& t) { return !t.variants.empty(); }

// "trial,seed[,variant],outcome,reason" of a row.
std::string rowKey(const StudyTable& t, const TrialRow& r) {
  std::string s = std::to_string(r.trial) + "," + std::to_string(r.seed);
  if (hasVariants(t)) s += "," + cell(t.variants.at(static_cast<std::size_t>(r.variant)).name);
  return s + "," + toString(r.outcome) + "," + cell(r.reason);
}

std::string keyHeader(const StudyTable& t) {
  return hasVariants(t) ? "trial,seed,variant,outcome,reason" : "trial,seed,outcome,reason";
}

std::string trialsCsv(const StudyTable& t) {
  std::string s = keyHeader(t);
  for (const auto& c : t.value_columns) s += "," + c;
  s += "\n";
  for (const auto& r : t.rows) {
    s += rowKey(t, r);
    for (double v : r.values) s += "," + number(v);
    s += "\n";
  }
  return s;
}

std::string failuresCsv(const StudyTable& t) {
  std::string s = keyHeader(t) + ",message\n";
  for (const auto& r : t.rows)
    if (r.outcome != Outcome::reached) s += rowKey(t, r) + "," + cell(r.message) + "\n";
  return s;
}

// Bins of the figures: about ten rows each, at most eight.
int binsFor(std::size_t rows) { return std::max(1, std::min(8, static_cast<int>(rows) / 10)); }

// The x range of the data with a 2 % margin, the rate axis [0, 1] likewise.
std::array<double, 4> rateRange(double lo, double hi) {
  return {lo - 0.02 * (hi - lo + 1), hi + 0.02 * (hi - lo + 1), -0.02, 1.02};
}

const std::string& panelOf(const Variant& v) { return v.panel.empty() ? v.name : v.panel; }

std::size_t xIndex(const StudyTable& t) {
  const auto it = std::find(t.value_columns.begin(), t.value_columns.end(), t.x_column);
  return static_cast<std::size_t>(it - t.value_columns.begin());
}

// The rate of rows with `outcome` among `rows`, in `bins` bins of x over [lo, hi]: a curve and its 95 %
// interval's lower and upper curves.
std::array<report::Curve, 3> binnedRate(const std::vector<const TrialRow*>& rows, std::size_t xc, Outcome outcome,
                                        int bins, double lo, double hi) {
  std::array<report::Curve, 3> c;
  const double width = (hi - lo) / bins + 1e-12;
  for (int b = 0; b < bins; ++b) {
    int k = 0, n = 0;
    for (const TrialRow* r : rows)
      if (std::min(bins - 1, static_cast<int>((r->values[xc] - lo) / width)) == b) {
        ++n;
        k += r->outcome == outcome;
      }
    if (n == 0) continue;
    const Rate w = wilson(k, n);
    const double x = lo + (b + 0.5) * width;
    for (auto& curve : c) curve.x.push_back(x);
    c[0].y.push_back(w.rate);
    c[1].y.push_back(w.lo);
    c[2].y.push_back(w.hi);
  }
  return c;
}

// Outcome rates against the x column, in bins of equal width, with their 95 % intervals.
report::Axes outcomeAxes(const StudyTable& t) {
  report::Axes a = report::lineAxes(t.experiment + " study: outcome rates (95 % intervals, dotted)", t.x_label, "rate");
  const std::size_t xc = xIndex(t);
  if (xc == t.value_columns.size() || t.rows.empty()) return a;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::vector<const TrialRow*> rows;
  for (const auto& r : t.rows) lo = std::min(lo, r.values[xc]), hi = std::max(hi, r.values[xc]), rows.push_back(&r);
  const int bins = binsFor(t.rows.size());
  const char* styles[3][2] = {{"g-2o", "g:1"}, {"b-2s", "b:1"}, {"r-2x", "r:1"}};
  for (int o = 0; o < 3; ++o) {
    auto c = binnedRate(rows, xc, static_cast<Outcome>(o), bins, lo, hi);
    c[0].label = toString(static_cast<Outcome>(o));
    c[0].style = styles[o][0];
    c[1].style = c[2].style = styles[o][1];
    for (auto& curve : c) a.curves.push_back(std::move(curve));
  }
  a.range = rateRange(lo, hi);
  return a;
}

// With variants: one panel per panel label, the rate of reached against x for each of its variants.
report::Figure variantFigure(const StudyTable& t) {
  report::Figure fig;
  std::vector<std::string> panels;
  for (const auto& v : t.variants)
    if (std::find(panels.begin(), panels.end(), panelOf(v)) == panels.end()) panels.push_back(panelOf(v));
  fig.columns = panels.size() > 1 ? 2 : 1;
  fig.width_px = fig.columns == 1 ? 1000 : 1400;
  fig.height_px = 150 + 450 * static_cast<int>((panels.size() + fig.columns - 1) / fig.columns);
  const std::size_t xc = xIndex(t);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  if (xc < t.value_columns.size())
    for (const auto& r : t.rows) lo = std::min(lo, r.values[xc]), hi = std::max(hi, r.values[xc]);
  const char* colours = "gbrcmyhk";
  for (const auto& p : panels) {
    report::Axes a = report::lineAxes(p + ": reached (95 % CI dotted)", t.x_label, "rate of reached");
    int shown = 0;
    for (std::size_t v = 0; v < t.variants.size() && xc < t.value_columns.size(); ++v) {
      if (panelOf(t.variants[v]) != p) continue;
      std::vector<const TrialRow*> rows;
      for (const auto& r : t.rows)
        if (r.variant == static_cast<int>(v)) rows.push_back(&r);
      if (rows.empty()) continue;
      auto c = binnedRate(rows, xc, Outcome::reached, binsFor(rows.size()), lo, hi);
      const char colour = colours[shown++ % 8];
      c[0].label = t.variants[v].name;
      c[0].style = std::string(1, colour) + "-2o";
      c[1].style = c[2].style = std::string(1, colour) + ":1";
      for (auto& curve : c) a.curves.push_back(std::move(curve));
    }
    if (std::isfinite(lo)) a.range = rateRange(lo, hi);
    a.legend_corner = 0;
    fig.panels.push_back(std::move(a));
  }
  return fig;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) out.push_back(c);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::vector<std::vector<std::string>> readCsv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw common::InputError(file.string() + ": cannot be read");
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) rows.push_back(split(line));
  if (rows.empty()) throw common::InputError(file.string() + ": is empty (no header)");
  return rows;
}

Outcome outcomeOf(const std::string& s, const std::filesystem::path& file) {
  for (Outcome o : {Outcome::reached, Outcome::declined, Outcome::failed})
    if (s == toString(o)) return o;
  throw common::InputError(file.string() + ": unknown outcome \"" + s + "\"");
}

std::size_t columnIndex(const StudyTable& t, const std::string& name) {
  const auto it = std::find(t.value_columns.begin(), t.value_columns.end(), name);
  if (it == t.value_columns.end()) throw std::logic_error("study: no value column " + name);
  return static_cast<std::size_t>(it - t.value_columns.begin());
}

// The table's rate columns (k of the finite values above 0.5) and RMS columns over `rows`, into out.
void addColumnStatistics(const StudyTable& t, const std::vector<const TrialRow*>& rows, nlohmann::json& out) {
  if (!t.rate_columns.empty()) {
    nlohmann::json rates = nlohmann::json::object();
    for (const RateColumn& rc : t.rate_columns) {
      const std::size_t c = columnIndex(t, rc.column);
      int k = 0, n = 0;
      for (const TrialRow* r : rows)
        if (std::isfinite(r->values[c])) ++n, k += r->values[c] > 0.5;
      nlohmann::json j = n > 0 ? rateJson(wilson(k, n))
                               : nlohmann::json{{"count", 0}, {"of", 0}, {"rate", nullptr}, {"ci95", nullptr}};
      j["stated"] = finiteOrNull(rc.stated);
      rates[rc.column] = j;
    }
    out["rates"] = rates;
  }
  if (!t.rms_columns.empty()) {
    nlohmann::json rms = nlohmann::json::object();
    for (const std::string& name : t.rms_columns) {
      const std::size_t c = columnIndex(t, name);
      double sum = 0;
      std::vector<double> magnitudes;
      for (const TrialRow* r : rows)
        if (std::isfinite(r->values[c])) sum += r->values[c] * r->values[c], magnitudes.push_back(std::abs(r->values[c]));
      const double n = static_cast<double>(magnitudes.size());
      // And the robust spread 1.4826 x median |x| (1 for standard normal errors, blind to a few wild ones).
      rms[name] = {{"rms", finiteOrNull(n > 0 ? std::sqrt(sum / n) : std::nan(""))},
                   {"robust_sigma", finiteOrNull(1.482602218505602 * median(magnitudes))},
                   {"of", magnitudes.size()}};
    }
    out["rms"] = rms;
  }
}

// Outcomes, reasons and medians over `rows`.
nlohmann::json outcomeSummary(const StudyTable& t, const std::vector<const TrialRow*>& rows) {
  const int n = static_cast<int>(rows.size());
  nlohmann::json outcomes, declined = nlohmann::json::object(), failed = nlohmann::json::object();
  std::map<std::string, int> by_declined, by_failed;
  int counts[3] = {0, 0, 0}, violated = 0;
  for (const TrialRow* r : rows) {
    ++counts[static_cast<int>(r->outcome)];
    violated += r->outcome == Outcome::failed && r->reason.rfind("violated", 0) == 0;
    if (r->outcome == Outcome::declined) ++by_declined[r->reason];
    if (r->outcome == Outcome::failed) ++by_failed[r->reason];
  }
  for (int o = 0; o < 3; ++o) outcomes[toString(static_cast<Outcome>(o))] = rateJson(wilson(counts[o], n));
  for (const auto& [reason, k] : by_declined) declined[reason] = rateJson(wilson(k, n));
  for (const auto& [reason, k] : by_failed) failed[reason] = rateJson(wilson(k, n));
  nlohmann::json medians = nlohmann::json::object();
  for (std::size_t c = 0; c < t.value_columns.size(); ++c) {
    std::vector<double> v;
    for (const TrialRow* r : rows)
      if (r->outcome == Outcome::reached) v.push_back(r->values[c]);
    medians[t.value_columns[c]] = finiteOrNull(median(v));
  }
  nlohmann::json out = {{"trials", n},
                         {"outcomes", outcomes},
                         {"declined_by_reason", declined},
                         {"failed_by_reason", failed},
                         {"moved_and_violated", violated},
                         {"violated_of_moved", rateJson(wilson(violated, counts[0] + counts[2]))},
                         {"medians_over_reached", medians}};
  addColumnStatistics(t, rows, out);
  return out;
}

}  // namespace

nlohmann::json summarise(const StudyTable& t) {
  if (!hasVariants(t)) {
    std::vector<const TrialRow*> rows;
    for (const auto& r : t.rows) rows.push_back(&r);
    nlohmann::json s = outcomeSummary(t, rows);
    s["experiment"] = t.experiment;
    s["study"] = t.metadata;
    return s;
  }
  nlohmann::json per = nlohmann::json::object(), order = nlohmann::json::array();
  std::set<int> trials;
  for (std::size_t v = 0; v < t.variants.size(); ++v) {
    std::vector<const TrialRow*> rows;
    for (const auto& r : t.rows)
      if (r.variant == static_cast<int>(v)) rows.push_back(&r), trials.insert(r.trial);
    per[t.variants[v].name] = outcomeSummary(t, rows);
    order.push_back(t.variants[v].name);
  }
  return {{"experiment", t.experiment},
          {"trials", static_cast<int>(trials.size())},
          {"variant_order", order},
          {"variants", per},
          {"study", t.metadata}};
}

namespace {

namespace fs = std::filesystem;

// What identifies a shard's journal: the study (experiment, its columns and variants, its metadata: scenario,
// seed, trials, ...) and the shard.
nlohmann::json journalHeader(const StudyPlan& plan, const StudyTable& t) {
  nlohmann::json variants = nlohmann::json::array();
  for (const auto& v : t.variants) variants.push_back(v.name);
  return {{"uvs_study_journal", 1},
          {"experiment", t.experiment},
          {"shard", std::to_string(plan.shard_index) + "/" + std::to_string(plan.shard_count)},
          {"variants", variants},
          {"value_columns", t.value_columns},
          {"metadata", t.metadata}};
}

std::string shortJson(const nlohmann::json& j) {
  std::string s = j.dump();
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

// Why a journal's header is not this run's, naming the first thing that differs; empty if it is.
std::string headerMismatch(const nlohmann::json& found, const nlohmann::json& want) {
  for (const char* key : {"uvs_study_journal", "experiment", "shard", "variants", "value_columns"})
    if (found.value(key, nlohmann::json()) != want.at(key))
      return std::string("its ") + key + " differs (" + shortJson(found.value(key, nlohmann::json())) + ", this run " +
             shortJson(want.at(key)) + ")";
  const nlohmann::json fm = found.value("metadata", nlohmann::json::object());
  for (const bool primitive : {true, false})  // the seed and trial count before the scenario, which holds the seed too
    for (const auto& [key, value] : want.at("metadata").items()) {
      if (value.is_primitive() != primitive) continue;
      if (!fm.is_object() || !fm.contains(key)) return "it has no " + key;
      if (fm.at(key) != value)
        return "its " + key + " differs" +
               (primitive ? " (" + shortJson(fm.at(key)) + ", this run " + shortJson(value) + ")" : "");
    }
  if (fm.size() != want.at("metadata").size()) return "its metadata differs";
  return {};
}

nlohmann::json rowJson(const TrialRow& r) {
  nlohmann::json values = nlohmann::json::array();
  for (double v : r.values) values.push_back(number(v));  // text at 17 digits: exact, and nan/inf survive
  return {{"seed", r.seed}, {"variant", r.variant}, {"outcome", toString(r.outcome)},
          {"reason", r.reason}, {"message", r.message}, {"values", values}};
}

TrialRow rowFromJson(const nlohmann::json& j, int trial, const fs::path& file) {
  TrialRow r;
  r.trial = trial;
  r.seed = j.at("seed").get<std::uint64_t>();
  r.variant = j.at("variant").get<int>();
  r.outcome = outcomeOf(j.at("outcome").get<std::string>(), file);
  r.reason = j.at("reason").get<std::string>();
  r.message = j.at("message").get<std::string>();
  for (const auto& v : j.at("values")) r.values.push_back(std::strtod(v.get<std::string>().c_str(), nullptr));
  return r;
}

// The journal of a shard: reads what an earlier run left, then appends each finished trial as one line.
class Journal {
 public:
  Journal(const StudyPlan& plan, StudyTable& t, const std::vector<int>& trials, std::size_t per_trial)
      : file_(plan.folder / kJournalFile) {
    const nlohmann::json header = journalHeader(plan, t);
    done_.assign(trials.size(), false);
    std::error_code ec;
    if (fs::exists(file_, ec)) {
      resume(plan, t, trials, per_trial, header);
    } else {
      if (!report::RunFolder::replaceable(plan.folder))
        throw common::InputError("--out " + plan.folder.string() +
                                 ": exists and is not a uvs run folder (no summary.json); refusing to write into it");
      fs::create_directories(plan.folder, ec);
      if (ec) throw common::InputError("--out " + plan.folder.string() + ": cannot be created: " + ec.message());
      out_.open(file_, std::ios::binary | std::ios::trunc);
      out_ << header.dump() << "\n" << std::flush;
    }
    if (!out_) throw common::InputError(file_.string() + ": cannot be written");
  }

  const std::vector<bool>& done() const { return done_; }

  void append(const StudyTable& t, std::size_t slot, int trial, std::size_t per_trial) {
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t v = 0; v < per_trial; ++v) rows.push_back(rowJson(t.rows[per_trial * slot + v]));
    out_ << nlohmann::json{{"trial", trial}, {"rows", rows}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
         << "\n" << std::flush;  // one whole line per trial: a kill leaves at most a torn last line
    if (!out_) throw std::runtime_error(file_.string() + ": write failed");
  }

 private:
  void resume(const StudyPlan& plan, StudyTable& t, const std::vector<int>& trials, std::size_t per_trial,
              const nlohmann::json& header) {
    const std::string where = plan.folder.string();
    std::ifstream in(file_, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t pos = 0, good_end = 0;
    int line_no = 0;
    while (pos < text.size()) {
      const std::size_t eol = text.find('\n', pos);
      if (eol == std::string::npos) break;  // a torn last line, from a kill mid-write: dropped below
      ++line_no;
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(text.begin() + static_cast<std::ptrdiff_t>(pos), text.begin() + static_cast<std::ptrdiff_t>(eol));
      } catch (const nlohmann::json::exception& e) {
        throw common::InputError(file_.string() + ": line " + std::to_string(line_no) + " is not JSON (" + e.what() +
                                 "); remove the folder to start the shard again");
      }
      pos = eol + 1;
      if (line_no == 1) {
        const std::string why = j.is_object() ? headerMismatch(j, header) : "it is not a study journal";
        if (!why.empty())
          throw common::InputError("--out " + where + ": holds an unfinished shard of another study (" + why +
                                   "); remove it or choose another --out");
        good_end = pos;
        continue;
      }
      try {
        const int trial = j.at("trial").get<int>();
        const auto it = std::lower_bound(trials.begin(), trials.end(), trial);
        if (it == trials.end() || *it != trial) throw common::InputError("trial " + std::to_string(trial) + " is not of this shard");
        const std::size_t slot = static_cast<std::size_t>(it - trials.begin());
        const auto& rows = j.at("rows");
        if (rows.size() != per_trial) throw common::InputError(std::to_string(rows.size()) + " rows, not " + std::to_string(per_trial));
        for (std::size_t v = 0; v < per_trial; ++v) {
          TrialRow r = rowFromJson(rows[v], trial, file_);
          if (r.values.size() != t.value_columns.size() || r.variant != static_cast<int>(v))
            throw common::InputError("a row does not fit the study's columns");
          t.rows[per_trial * slot + v] = std::move(r);
        }
        done_[slot] = true;
      } catch (const std::exception& e) {
        throw common::InputError(file_.string() + ": line " + std::to_string(line_no) + ": " + e.what() +
                                 "; remove the folder to start the shard again");
      }
      good_end = pos;
    }
    if (line_no == 0) {  // killed before the header was whole: start afresh
      out_.open(file_, std::ios::binary | std::ios::trunc);
      out_ << header.dump() << "\n" << std::flush;
      return;
    }
    std::error_code ec;
    fs::resize_file(file_, good_end, ec);  // drop a torn last line
    if (ec) throw common::InputError(file_.string() + ": cannot be truncated: " + ec.message());
    out_.open(file_, std::ios::binary | std::ios::app);
  }

  fs::path file_;
  std::ofstream out_;
  std::vector<bool> done_;
};

}  // namespace

void runTrials(const StudyPlan& plan, StudyTable& table, const TrialBody& body, const ProgressFn& progress) {
  plan.validate();
  const std::vector<int> trials = shardTrials(plan);
  if (trials.empty() || table.rows.empty() || table.rows.size() % trials.size() != 0)
    throw std::logic_error("runTrials: table.rows must hold R rows for each of the shard's trials");
  const std::size_t per_trial = table.rows.size() / trials.size();
  std::optional<Journal> journal;
  if (!plan.folder.empty()) journal.emplace(plan, table, trials, per_trial);
  std::vector<std::size_t> slots;
  for (std::size_t i = 0; i < trials.size(); ++i)
    if (!journal || !journal->done()[i]) slots.push_back(i);
  Progress p{static_cast<int>(trials.size() - slots.size()), static_cast<int>(trials.size()), 0};
  p.resumed = p.done;
  if (progress) progress(p);
  runSlots(plan, trials, slots, body, [&](std::size_t slot) {
    if (journal) journal->append(table, slot, trials[slot], per_trial);
    ++p.done;
    if (progress) progress(p);
  });
}

void writeStudyFolder(const std::filesystem::path& out, const StudyTable& t) {
  report::RunFolder folder(out);
  folder.writeJson("summary.json", summarise(t));
  nlohmann::json meta = {{"experiment", t.experiment},
                         {"value_columns", t.value_columns},
                         {"x_column", t.x_column},
                         {"x_label", t.x_label},
                         {"metadata", t.metadata}};
  if (!t.rate_columns.empty()) {
    meta["rate_columns"] = nlohmann::json::array();
    for (const RateColumn& rc : t.rate_columns) meta["rate_columns"].push_back({{"column", rc.column}, {"stated", finiteOrNull(rc.stated)}});
  }
  if (!t.rms_columns.empty()) meta["rms_columns"] = t.rms_columns;
  if (hasVariants(t)) {
    meta["variants"] = nlohmann::json::array();
    for (const auto& v : t.variants) meta["variants"].push_back({{"name", v.name}, {"panel", v.panel}});
  }
  folder.writeJson("study.json", meta);
  folder.writeText("trials.csv", trialsCsv(t));
  folder.writeText("failures.csv", failuresCsv(t));
  if (hasVariants(t))
    report::savePng(variantFigure(t), folder.path("study.png"));
  else
    report::savePng(outcomeAxes(t), folder.path("study.png"), 1000, 600);
  folder.commit();
}

namespace {

std::vector<Variant> variantsOf(const nlohmann::json& meta) {
  std::vector<Variant> v;
  if (meta.contains("variants"))
    for (const auto& j : meta.at("variants")) v.push_back({j.at("name").get<std::string>(), j.at("panel").get<std::string>()});
  return v;
}

nlohmann::json readStudyJson(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::exists(dir / kJournalFile, ec))
    throw common::InputError(dir.string() + ": is an unfinished shard (" + kJournalFile +
                             "); run the shard again to finish it");
  std::ifstream in(dir / "study.json");
  if (!in) throw common::InputError((dir / "study.json").string() + ": missing (not a study run folder)");
  try {
    nlohmann::json meta;
    in >> meta;
    return meta;
  } catch (const std::exception& e) {
    throw common::InputError((dir / "study.json").string() + ": " + e.what());
  }
}

}  // namespace

StudyTable mergeStudyFolders(const std::vector<std::filesystem::path>& folders) {
  if (folders.empty()) throw common::InputError("study merge: give the run folders of the shards");
  StudyTable t;
  using Key = std::pair<int, int>;  // trial, variant
  std::map<Key, std::string> messages;
  std::map<Key, TrialRow> rows;
  nlohmann::json first_variants;
  for (std::size_t f = 0; f < folders.size(); ++f) {
    const auto& dir = folders[f];
    const nlohmann::json meta = readStudyJson(dir);
    try {
      if (f == 0) {
        t.experiment = meta.at("experiment").get<std::string>();
        t.value_columns = meta.at("value_columns").get<std::vector<std::string>>();
        t.x_column = meta.at("x_column").get<std::string>();
        t.x_label = meta.at("x_label").get<std::string>();
        t.metadata = meta.at("metadata");
        t.variants = variantsOf(meta);
        first_variants = meta.value("variants", nlohmann::json());
        for (const auto& rc : meta.value("rate_columns", nlohmann::json::array()))
          t.rate_columns.push_back({rc.at("column").get<std::string>(),
                                    rc.at("stated").is_null() ? std::nan("") : rc.at("stated").get<double>()});
        t.rms_columns = meta.value("rms_columns", std::vector<std::string>());
      } else if (meta.at("experiment") != t.experiment || meta.at("metadata") != t.metadata ||
                 meta.value("variants", nlohmann::json()) != first_variants) {
        throw common::InputError(dir.string() + ": is a shard of another study (experiment, scenario or seed differ)");
      }
    } catch (const nlohmann::json::exception& e) {
      throw common::InputError((dir / "study.json").string() + ": " + e.what());
    }
    const std::size_t keys = hasVariants(t) ? 5 : 4;  // trial, seed, [variant,] outcome, reason
    auto variantIndex = [&](const std::string& name, const std::filesystem::path& file) {
      if (!hasVariants(t)) return 0;
      for (std::size_t v = 0; v < t.variants.size(); ++v)
        if (t.variants[v].name == name) return static_cast<int>(v);
      throw common::InputError(file.string() + ": unknown variant \"" + name + "\"");
    };
    for (const auto& c : readCsv(dir / "failures.csv"))
      if (c.size() >= keys + 1 && c[0] != "trial")
        messages[{std::stoi(c[0]), variantIndex(c[2], dir / "failures.csv")}] = c[keys];
    const auto csv = readCsv(dir / "trials.csv");
    for (std::size_t i = 1; i < csv.size(); ++i) {
      const auto& c = csv[i];
      if (c.size() != keys + t.value_columns.size())
        throw common::InputError((dir / "trials.csv").string() + ": line " + std::to_string(i + 1) + " has " +
                         std::to_string(c.size()) + " cells, the header " + std::to_string(keys + t.value_columns.size()));
      TrialRow r;
      r.trial = std::stoi(c[0]);
      r.seed = std::stoull(c[1]);
      r.variant = variantIndex(c[2], dir / "trials.csv");
      r.outcome = outcomeOf(c[keys - 2], dir / "trials.csv");
      r.reason = c[keys - 1];
      for (std::size_t v = keys; v < c.size(); ++v) r.values.push_back(std::strtod(c[v].c_str(), nullptr));
      if (!rows.emplace(Key{r.trial, r.variant}, r).second)
        throw common::InputError(dir.string() + ": trial " + std::to_string(r.trial) + " is in two shards");
    }
  }
  for (auto& [key, r] : rows) {
    if (messages.count(key)) r.message = messages[key];
    t.rows.push_back(r);
  }
  return t;
}

}  // namespace uvs::study

#pragma once
// Probes: measures sampled during a run (online) or from saved frames by
// `demix analyze` (offline). A probe turns each Snapshot into rows of CSV
// files named after it (`<name>.csv`, `<name>_<part>.csv`, with a header and
// units) and, after the last sample, a JSON summary where the measure has one
// (fits, means over a window). Online and offline runs use the same code.
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/binary_io.hpp"
#include "measure/probe_spec.hpp"
#include "measure/snapshot.hpp"

namespace demix {

// One CSV file written row by row and flushed, so a run cut short leaves
// whole rows. Its length is saved with a checkpoint and restored on resume.
class CsvSink {
 public:
  void open(const std::string& path, const std::string& header);
  bool is_open() const { return out_.is_open(); }
  std::ofstream& out() { return out_; }
  void end_row();
  void save(BinaryWriter& w);
  void load(BinaryReader& r, const std::string& path);

 private:
  std::ofstream out_;
};

class Probe {
 public:
  Probe(ProbeSpec spec, std::string dir) : spec_(std::move(spec)), dir_(std::move(dir)) {}
  virtual ~Probe() = default;
  const ProbeSpec& spec() const { return spec_; }
  virtual void sample(const Snapshot& s) = 0;
  // After the last sample: summaries that need the whole series.
  virtual void finish() {}
  void save(BinaryWriter& w);
  void load(BinaryReader& r);

 protected:
  // The CSV `<name><suffix>.csv`, opened with `header` on first use.
  CsvSink& sink(const std::string& suffix, const std::string& header);
  std::string path(const std::string& suffix) const { return dir_ + "/" + spec_.name + suffix; }
  void write_json(const std::string& suffix, const nlohmann::json& j) const;
  virtual void save_state(BinaryWriter&) const {}
  virtual void load_state(BinaryReader&) {}
  static std::string species_name(const Snapshot& s, int k);

  ProbeSpec spec_;
  std::string dir_;

 private:
  std::vector<std::pair<std::string, std::unique_ptr<CsvSink>>> sinks_;
};

std::unique_ptr<Probe> make_probe(const ProbeSpec& spec, const std::string& dir);

// The probes of a run and their schedule: a probe samples at step 0 and
// every round(every / dt) steps (counted over the whole run) while one of its
// stages runs.
class ProbeSet {
 public:
  ProbeSet() = default;
  ProbeSet(const std::vector<ProbeSpec>& specs, const std::string& dir, double dt);
  bool empty() const { return probes_.empty(); }
  bool any_due(std::int64_t step, const std::string& stage, bool& contacts) const;
  void sample_due(const Snapshot& s, std::int64_t step, const std::string& stage);
  // Offline: every probe whose stages include `stage` samples this snapshot.
  void sample_all(const Snapshot& s, const std::string& stage, bool& contacts_missing);
  bool needs_contacts() const;
  void finish();
  void save(BinaryWriter& w);
  void load(BinaryReader& r);

 private:
  bool in_stage(const Probe& p, const std::string& stage) const;
  std::vector<std::unique_ptr<Probe>> probes_;
  std::vector<std::int64_t> every_steps_;
};

}  // namespace demix

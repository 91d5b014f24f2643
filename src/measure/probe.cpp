#include "measure/probe.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "measure/probes_internal.hpp"

namespace demix {

namespace fs = std::filesystem;

void CsvSink::open(const std::string& path, const std::string& header) {
  fs::create_directories(fs::path(path).parent_path());
  out_.open(path, std::ios::trunc);
  if (!out_) throw OutputError(fmt::format("cannot write {}", path));
  out_ << header << '\n';
  out_.flush();
}

void CsvSink::end_row() {
  out_ << '\n';
  out_.flush();
  if (!out_) throw OutputError("a probe file could not be written (disk full?)");
}

void CsvSink::save(BinaryWriter& w) {
  out_.flush();
  w.put<std::uint64_t>(static_cast<std::uint64_t>(out_.tellp()));
}

void CsvSink::load(BinaryReader& r, const std::string& path) {
  const auto length = r.get<std::uint64_t>();
  if (out_.is_open()) out_.close();
  if (fs::exists(path) && fs::file_size(path) >= length) fs::resize_file(path, length);
  out_.open(path, std::ios::app);
  if (!out_) throw OutputError(fmt::format("cannot reopen {} to resume", path));
}

CsvSink& Probe::sink(const std::string& suffix, const std::string& header) {
  for (auto& [s, k] : sinks_)
    if (s == suffix) return *k;
  sinks_.emplace_back(suffix, std::make_unique<CsvSink>());
  sinks_.back().second->open(path(suffix) + ".csv", header);
  return *sinks_.back().second;
}

void Probe::write_json(const std::string& suffix, const nlohmann::json& j) const {
  write_atomically(path(suffix) + ".json", [&](std::ostream& o) { o << j.dump(2) << '\n'; });
}

std::string Probe::species_name(const Snapshot& s, int k) {
  return k >= 0 && k < static_cast<int>(s.species_names.size()) ? s.species_names[k] : fmt::format("species{}", k);
}

void Probe::save(BinaryWriter& w) {
  w.put<std::uint64_t>(sinks_.size());
  for (auto& [suffix, k] : sinks_) {
    w.put_string(suffix);
    k->save(w);
  }
  save_state(w);
}

void Probe::load(BinaryReader& r) {
  sinks_.clear();
  const auto n = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < n; ++k) {
    std::string suffix = r.get_string();
    sinks_.emplace_back(suffix, std::make_unique<CsvSink>());
    sinks_.back().second->load(r, path(suffix) + ".csv");
  }
  load_state(r);
}

std::unique_ptr<Probe> make_probe(const ProbeSpec& spec, const std::string& dir) {
  if (auto p = make_segregation_probe(spec, dir)) return p;
  if (auto p = make_contact_probe(spec, dir)) return p;
  if (auto p = make_flow_probe(spec, dir)) return p;
  if (auto p = make_count_probe(spec, dir)) return p;
  if (auto p = make_coarse_grain_probe(spec, dir)) return p;
  throw std::logic_error("make_probe: measure without a probe");
}

ProbeSet::ProbeSet(const std::vector<ProbeSpec>& specs, const std::string& dir, double dt) {
  if (!specs.empty()) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw OutputError(fmt::format("cannot create the probe folder '{}': {}", dir, ec.message()));
  }
  for (const ProbeSpec& s : specs) {
    probes_.push_back(make_probe(s, dir));
    every_steps_.push_back(std::max<std::int64_t>(1, std::llround(s.every / dt)));
  }
}

bool ProbeSet::in_stage(const Probe& p, const std::string& stage) const {
  const auto& st = p.spec().stages;
  return st.empty() || std::find(st.begin(), st.end(), stage) != st.end();
}

bool ProbeSet::any_due(std::int64_t step, const std::string& stage, bool& contacts) const {
  bool any = false;
  contacts = false;
  for (std::size_t k = 0; k < probes_.size(); ++k)
    if (step % every_steps_[k] == 0 && in_stage(*probes_[k], stage)) {
      any = true;
      contacts = contacts || probes_[k]->spec().contacts_needed();
    }
  return any;
}

void ProbeSet::sample_due(const Snapshot& s, std::int64_t step, const std::string& stage) {
  for (std::size_t k = 0; k < probes_.size(); ++k)
    if (step % every_steps_[k] == 0 && in_stage(*probes_[k], stage)) probes_[k]->sample(s);
}

void ProbeSet::sample_all(const Snapshot& s, const std::string& stage, bool& contacts_missing) {
  contacts_missing = false;
  for (auto& p : probes_) {
    if (!in_stage(*p, stage)) continue;
    if (p->spec().contacts_needed() && !s.has_contacts) {
      contacts_missing = true;
      continue;
    }
    p->sample(s);
  }
}

bool ProbeSet::needs_contacts() const {
  return std::any_of(probes_.begin(), probes_.end(), [](const auto& p) { return p->spec().contacts_needed(); });
}

void ProbeSet::finish() {
  for (auto& p : probes_) p->finish();
}

void ProbeSet::save(BinaryWriter& w) {
  for (auto& p : probes_) p->save(w);
}

void ProbeSet::load(BinaryReader& r) {
  for (auto& p : probes_) p->load(r);
}

}  // namespace demix

// Checkpoint files of specimen runs and the run index (checkpoint_state.hpp).
#include "checkpoint_state.hpp"

#include "mpi_context.hpp"

#include <sstream>

namespace stratum::driver {

void put_archive(Checkpoint& checkpoint, const dem::StateArchive& archive,
                 const std::string& prefix) {
  for (const auto& [name, v] : archive.all_reals())
    checkpoint.put(prefix + name, v);
  for (const auto& [name, v] : archive.all_integers())
    checkpoint.put(prefix + name, v);
  for (const auto& [name, v] : archive.all_bytes())
    checkpoint.put(prefix + name, v);
  for (const auto& [name, v] : archive.all_texts())
    checkpoint.set_attribute(prefix + name, v);
}

dem::StateArchive get_archive(const Checkpoint& checkpoint, const std::string& prefix) {
  dem::StateArchive a;
  auto strip = [&](const std::string& name, std::string& out) {
    if (name.compare(0, prefix.size(), prefix) != 0)
      return false;
    out = name.substr(prefix.size());
    return true;
  };
  std::string n;
  for (const auto& name : checkpoint.names()) {
    if (!strip(name, n))
      continue;
    // A checkpoint entry has exactly one type; try them in turn (the typed getters throw).
    try {
      a.put(n, checkpoint.doubles(name));
    } catch (const Hdf5Error&) {
      try {
        a.put(n, checkpoint.ints(name));
      } catch (const Hdf5Error&) {
        a.put(n, checkpoint.bytes(name));
      }
    }
  }
  for (const auto& name : checkpoint.attribute_names())
    if (strip(name, n))
      a.put_text(n, checkpoint.attribute(name));
  return a;
}

SpecimenCheckpoint RunCheckpoint::for_specimen(const std::string& specimen) const {
  SpecimenCheckpoint s;
  s.enabled = enabled;
  s.file = out_dir / specimen / "checkpoint.h5";
  s.specimen = specimen;
  s.interval_s = interval_s;
  s.resolved_case = resolved_case;
  s.restart = restart;
  s.allow_changed_case = allow_changed_case;
  s.allow_other_version = allow_other_version;
  return s;
}

double read_checkpoint_interval(Case& c) {
  return c.quantity("output.checkpoint_interval", Dim::time, 1800.0, Range::non_negative());
}

namespace {

// The first line where two case texts differ, for the refusal message.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ga = static_cast<bool>(std::getline(sa, la));
    const bool gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb)
      return "";
    if (!ga)
      la = "(end of file)";
    if (!gb)
      lb = "(end of file)";
    if (la != lb)
      return "line " + std::to_string(line) + ": checkpoint has '" + la + "', this run has '" + lb +
             "'";
  }
}

void check_case(const Checkpoint& c, const std::filesystem::path& file, const std::string& now,
                bool allow) {
  const std::string& then = c.attribute("resolved_case");
  if (then == now || allow)
    return;
  throw Hdf5Error(file.string() +
                  ": the checkpoint was written for another case (resolved case differs, " +
                  first_difference(then, now) +
                  "); restart with the same case and --set options, or pass "
                  "--allow-changed-case to continue with the changed case");
}

} // namespace

void check_code_version(const Checkpoint& checkpoint, const std::filesystem::path& file,
                        bool allow) {
  const std::string& then = checkpoint.written_by_version();
  if (then == code_version() || allow)
    return;
  throw Hdf5Error(file.string() + ": the checkpoint was written by stratum " + then +
                  ", this is stratum " + code_version() +
                  "; a restart continues bitwise only with the code that wrote the checkpoint "
                  "(rebuild that version, or pass --allow-other-version to continue with this "
                  "one anyway)");
}

RunCheckpoint prepare_run_checkpoint(const Case& c, const RunOptions& options,
                                     const std::string& kind, double interval_s,
                                     const std::vector<std::string>& specimens) {
  RunCheckpoint r;
  r.enabled = true;
  r.out_dir = options.out_dir;
  r.interval_s = interval_s;
  r.resolved_case = c.resolved_toml();
  r.allow_changed_case = options.allow_changed_case;
  r.allow_other_version = options.allow_other_version;
  if (options.restart) {
    const std::filesystem::path& file = *options.restart;
    const Checkpoint index = Checkpoint::load(file);
    if (!index.has("specimen_count")) {
      const bool specimen = index.has("state/core/step");
      throw Hdf5Error(file.string() +
                      (specimen
                           ? std::string(": a specimen checkpoint; --restart takes the run's index "
                                         "DIR/checkpoint.h5 (DIR = the --out directory of the run)")
                           : std::string(": a Stratum checkpoint but not a run index (no "
                                         "'specimen_count')")));
    }
    if (index.attribute("kind") != kind)
      throw Hdf5Error(file.string() + ": the checkpoint is of a '" + index.attribute("kind") +
                      "' run, this case is kind = '" + kind + "'");
    check_code_version(index, file, options.allow_other_version);
    check_case(index, file, r.resolved_case, options.allow_changed_case);
    if (std::filesystem::weakly_canonical(std::filesystem::absolute(file).parent_path()) !=
        std::filesystem::weakly_canonical(std::filesystem::absolute(options.out_dir)))
      throw Hdf5Error(file.string() +
                      ": restart the run into the directory that holds its "
                      "checkpoints: --out " +
                      file.parent_path().string() + " (given: --out " + options.out_dir.string() +
                      ")");
    r.restart = true;
  }
  Checkpoint index;
  index.set_attribute("kind", kind);
  index.set_attribute("resolved_case", r.resolved_case);
  std::string list;
  for (const auto& s : specimens)
    list += s + "/checkpoint.h5\n";
  index.set_attribute("specimen_checkpoints", list);
  index.put("specimen_count",
            std::vector<std::int64_t>{static_cast<std::int64_t>(specimens.size())});
  // Every rank checks the restart (each refuses alike); rank 0 alone writes the index. Specimen
  // checkpoints are written by the rank that runs the specimen (a shared output directory).
  if (mpi::is_root()) {
    std::filesystem::create_directories(options.out_dir);
    index.save(options.out_dir / "checkpoint.h5");
  }
  return r;
}

void check_specimen_checkpoint(const Checkpoint& checkpoint, const SpecimenCheckpoint& options) {
  if (!checkpoint.has("state/core/step"))
    throw Hdf5Error(options.file.string() + ": a Stratum checkpoint but not of a specimen run");
  const std::string& specimen = checkpoint.attribute("specimen");
  if (specimen != options.specimen)
    throw Hdf5Error(options.file.string() + ": checkpoint of specimen '" + specimen +
                    "', expected '" + options.specimen + "'");
  check_code_version(checkpoint, options.file, options.allow_other_version);
  check_case(checkpoint, options.file, options.resolved_case, options.allow_changed_case);
}

std::string resume_command(const RunOptions& options) {
  std::string cmd = "stratum run " + options.case_file.string();
  for (const auto& s : options.overrides)
    cmd += " --set '" + s + "'";
  cmd += " --out " + options.out_dir.string() + " --restart " +
         (options.out_dir / "checkpoint.h5").string();
  if (options.allow_changed_case)
    cmd += " --allow-changed-case";
  if (options.allow_other_version)
    cmd += " --allow-other-version";
  return cmd;
}

} // namespace stratum::driver

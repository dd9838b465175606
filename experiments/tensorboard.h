#pragma once
// TensorBoard event files of a run, in DIR/tb/ (named as TensorFlow names them: events.out.tfevents,
// the time, the host): one scalar per metrics.csv column at its env step, tagged by kind
// (eval/return, loss/q, stability/energy_ratio, time/wall_s, ...), and the resolved config as a text
// summary at step 0, flushed after every row so that a live TensorBoard follows the run.
// `tensorboard --logdir DIR` (or a sweep's directory, one run per folder) reads them.
//
// The format is TensorFlow's: TFRecord framing (the data's length as a little-endian uint64, the
// masked CRC-32C of those 8 bytes, the data, the masked CRC-32C of the data) around `Event`
// protocol buffers (tensorflow/core/util/event.proto: wall_time = 1, step = 2, file_version = 3,
// summary = 5; summary.proto: Summary.value = 1, Value.tag = 1, simple_value = 2, tensor = 8,
// metadata = 9; the text plugin's tensor of DT_STRING). Those few fields are written here by hand:
// no generated code and no protobuf library at build time; Debian has no CRC-32C library, so its
// table is here too (tested against the standard check value).

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace cdm::experiments {

// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78) and TFRecord's masked form of it.
uint32_t crc32c(const void* data, size_t size);
uint32_t masked_crc32c(const void* data, size_t size);

// The fields of an `Event` this project writes and reads.
struct TbEvent {
  double wall_time = 0.0;
  int64_t step = 0;
  std::string file_version;                                   // the first event of a file only
  std::vector<std::pair<std::string, float>> scalars;         // summary values {tag, simple_value}
  std::vector<std::pair<std::string, std::string>> texts;     // text-plugin values {tag, text}
};

std::string encode_event(const TbEvent& event);
// The inverse of encode_event (unknown fields skipped); cdm::InputError on malformed bytes.
TbEvent decode_event(const std::string& bytes);
// `data` framed as one TFRecord.
std::string tfrecord(const std::string& data);
// The records of an event file. A record cut off at the end (a writer killed mid-record) ends the
// list; a CRC that does not match is a cdm::InputError naming the file.
std::vector<std::string> read_tfrecords(const std::filesystem::path& path);
// Every event of every event file of `dir`, in file-name order.
std::vector<TbEvent> read_event_dir(const std::filesystem::path& dir);

// The tag of a metrics.csv column: eval_return → eval/return, q_loss → loss/q, energy_ratio →
// stability/energy_ratio, wall_s → time/wall_s, model_val_mse → model/val_mse, others `train/<name>`.
std::string tensorboard_tag(const std::string& column);

class TensorBoardWriter {
 public:
  // A new event file in `dir` (created when missing). Steps at or below the largest step already
  // in the directory's event files are not written again: a resumed run re-makes the rows after
  // its checkpoint, which an earlier process may have written, and TensorBoard shows one curve. An
  // earlier file that fails its CRC is skipped with a warning: logging never stops a resume.
  explicit TensorBoardWriter(const std::filesystem::path& dir);
  // Whether the directory held no event before this writer (the config text is written once).
  bool first() const { return last_step_ < 0; }
  const std::string& path() const { return path_; }
  void text(const std::string& tag, const std::string& text, int64_t step);
  // One scalar per column at `step`, then a flush; cdm::Error naming the file when it cannot be written.
  void scalars(const std::vector<std::string>& columns, const std::vector<double>& values, int64_t step);

 private:
  void write(TbEvent event);
  std::string path_;
  std::ofstream out_;
  int64_t last_step_ = -1;
};

}  // namespace cdm::experiments

// rosbag2's sqlite3 storage: tables topics(id, name, type, serialization_format, ...) and
// messages(id, topic_id, timestamp, data). Opened read-only and immutable, so a bag on a
// read-only disk (or one another process holds) is read without journal files.
#include "sylva/ros/rosbag2_sqlite.hpp"

#include <map>

#include <sqlite3.h>

#include "sylva/core/error.hpp"

namespace sylva::ros {
namespace {

struct Stmt {
  sqlite3_stmt* s = nullptr;
  Stmt(sqlite3* db, const char* sql, const std::string& path) {
    if (sqlite3_prepare_v2(db, sql, -1, &s, nullptr) != SQLITE_OK)
      throw Error(std::string("not a rosbag2 sqlite3 database: ") + sqlite3_errmsg(db), path);
  }
  ~Stmt() { sqlite3_finalize(s); }
  bool step(sqlite3* db, const std::string& path) {
    const int rc = sqlite3_step(s);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw Error(std::string("sqlite3: ") + sqlite3_errmsg(db), path);
  }
  std::string text(int col) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(s, col));
    return p ? std::string(p) : std::string();
  }
};

}  // namespace

SqliteBag::SqliteBag(const std::string& path) : path_(path) {
  std::string uri = "file:";
  for (char c : path) {  // URI-escape what sqlite's parser treats specially
    if (c == '?' || c == '#' || c == '%') {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", static_cast<unsigned char>(c));
      uri += buf;
    } else {
      uri += c;
    }
  }
  uri += "?immutable=1";
  if (sqlite3_open_v2(uri.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "cannot open";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error("cannot open sqlite3 bag: " + msg, path);
  }
  try {
    Stmt t(db_, "SELECT id, name, type, serialization_format FROM topics ORDER BY id", path_);
    while (t.step(db_, path_)) {
      ids_.push_back(sqlite3_column_int64(t.s, 0));
      topics_.push_back({t.text(1), t.text(2), t.text(3), 0});
    }
    Stmt c(db_, "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id", path_);
    while (c.step(db_, path_)) {
      const std::int64_t id = sqlite3_column_int64(c.s, 0);
      for (std::size_t k = 0; k < ids_.size(); ++k)
        if (ids_[k] == id) topics_[k].message_count = std::uint64_t(sqlite3_column_int64(c.s, 1));
      const std::int64_t lo = sqlite3_column_int64(c.s, 2), hi = sqlite3_column_int64(c.s, 3);
      start_ = (start_ == 0 || lo < start_) ? lo : start_;
      end_ = std::max(end_, hi);
    }
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

SqliteBag::~SqliteBag() { sqlite3_close(db_); }

void SqliteBag::read(const std::set<std::string>& topics, const std::function<void(const BagMessage&)>& f) const {
  std::map<std::int64_t, const BagTopic*> by_id;
  for (std::size_t k = 0; k < ids_.size(); ++k)
    if (topics.empty() || topics.count(topics_[k].name)) by_id[ids_[k]] = &topics_[k];
  if (by_id.empty()) return;
  Stmt m(db_, "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id", path_);
  while (m.step(db_, path_)) {
    const auto it = by_id.find(sqlite3_column_int64(m.s, 0));
    if (it == by_id.end()) continue;
    BagMessage msg;
    msg.topic = it->second;
    msg.log_time = sqlite3_column_int64(m.s, 1);
    const void* blob = sqlite3_column_blob(m.s, 2);
    const int n = sqlite3_column_bytes(m.s, 2);
    msg.data = std::string_view(static_cast<const char*>(blob), std::size_t(n));
    f(msg);
  }
}

nlohmann::json SqliteBag::storage() const {
  return {{"storage", "sqlite3"}, {"files", {path_}}, {"start_time_ns", start_}, {"end_time_ns", end_}};
}

}  // namespace sylva::ros

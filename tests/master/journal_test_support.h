// What the journal's tests share: a fresh scratch folder, and a JobSubmit with an output pattern.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::master {

inline std::filesystem::path journalScratch(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / ("job_journal_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline v1::JobSubmit submitTo(const std::string& pattern) {
  v1::JobSubmit s;
  s.set_output_pattern(pattern);
  s.set_priority(3);
  return s;
}

}  // namespace slabfarm::master

// protobuf logs every string field with invalid UTF-8 it parses (to stderr, a line per field):
// the fuzz targets that parse messages silence it, or the log costs more than the decoding.
// Included once per fuzz program; libFuzzer calls LLVMFuzzerInitialize before the first input.
#pragma once

#include <google/protobuf/stubs/logging.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

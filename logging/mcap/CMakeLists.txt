# The MCAP file format (mcap.dev/spec): the Bus that fans messages out to sinks,
# the chunked, indexed, CRC-checked file writer (zstd, lz4 or no compression,
# on its own thread) and the reader. Depends on common only (its profile).
find_package(PkgConfig REQUIRED)
pkg_check_modules(WACO_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(WACO_LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(WACO_ISAL REQUIRED IMPORTED_TARGET libisal)
find_package(Threads REQUIRED)

waco_module(waco_mcap
  SOURCES src/sink.cpp src/wire.cpp src/compression.cpp src/writer.cpp src/reader.cpp src/records.cpp
  DEPS Threads::Threads
  PRIVATE_DEPS waco_common PkgConfig::WACO_ZSTD PkgConfig::WACO_LZ4 PkgConfig::WACO_ISAL)

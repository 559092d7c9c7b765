#include "waco/common/io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace waco::common {

void WriteFileAtomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write (temporary file " + tmp + ")");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error(path + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename temporary file into place");
  }
}

void MakeDirectories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot create directory: " + ec.message());
}

void ReplaceDirectory(const std::string& staged, const std::string& path) {
  namespace fs = std::filesystem;
  const auto fail = [&](const std::string& why) {
    throw std::runtime_error(staged + " -> " + path + ": cannot replace the directory: " + why);
  };
  if (!fs::exists(path)) {
    if (std::rename(staged.c_str(), path.c_str()) != 0) fail(std::strerror(errno));
    return;
  }
  if (renameat2(AT_FDCWD, staged.c_str(), AT_FDCWD, path.c_str(), RENAME_EXCHANGE) != 0) {
    if (errno != EINVAL && errno != ENOSYS) fail(std::strerror(errno));
    // No exchange on this file system: the old content steps aside first.
    const std::string old = path + ".old";
    std::error_code ec;
    fs::remove_all(old, ec);
    if (std::rename(path.c_str(), old.c_str()) != 0) fail(std::strerror(errno));
    if (std::rename(staged.c_str(), path.c_str()) != 0) {
      const std::string why = std::strerror(errno);
      std::rename(old.c_str(), path.c_str());
      fail(why);
    }
    fs::remove_all(old, ec);
    return;
  }
  std::error_code ec;
  fs::remove_all(staged, ec);   // now the old content
}

std::string ResolvePath(const std::string& base_file, const std::string& relative) {
  std::filesystem::path r(relative);
  if (r.is_absolute()) return r.string();
  return (std::filesystem::path(base_file).parent_path() / r).lexically_normal().string();
}

namespace {

std::string Mib(std::uintmax_t bytes) {
  return std::to_string(bytes >> 20) + " MiB";
}

}  // namespace

std::uintmax_t CheckInputFile(const std::string& path, std::uintmax_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);   // follows symlinks
  const auto refuse = [&](const std::string& why) {
    return std::runtime_error(path + ": cannot open: " + why);
  };
  switch (st.type()) {
    case fs::file_type::regular: break;
    case fs::file_type::not_found: throw refuse("no such file");
    case fs::file_type::directory: throw refuse("is a directory, not a regular file");
    case fs::file_type::fifo: throw refuse("is a named pipe (FIFO), not a regular file");
    case fs::file_type::character: throw refuse("is a character device, not a regular file");
    case fs::file_type::block: throw refuse("is a block device, not a regular file");
    case fs::file_type::socket: throw refuse("is a socket, not a regular file");
    default: throw refuse(ec ? ec.message() : std::string("not a regular file"));
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw refuse(ec.message());
  if (size > max_bytes)
    throw refuse(std::to_string(size) + " bytes, more than the " + Mib(max_bytes) + " limit for this kind of file");
  return size;
}

std::string ReadInputFile(const std::string& path, std::uintmax_t max_bytes) {
  CheckInputFile(path, max_bytes);
  // O_NONBLOCK and fstat on the open descriptor: a file swapped for a FIFO after
  // the check neither blocks the open nor gets read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
    throw std::runtime_error(path + ": cannot open: changed into something other than a regular file");
  std::string text;
  text.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(path + ": read failed: " + std::strerror(errno));
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > max_bytes)
      throw std::runtime_error(path + ": grew past the " + Mib(max_bytes) + " limit while being read");
  }
  return text;
}

}  // namespace waco::common

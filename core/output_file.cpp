#include "flexframe/core/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

namespace {

[[noreturn]] void refuse(const std::string& path, const std::string& why) {
  throw WriteError(printable(path) + ": " + why);
}

std::string system_reason(int err) {
  return std::strerror(err);
}

/// The descriptor a standard-stream path names, or -1: /dev/stdout, /dev/stderr, /dev/fd/N,
/// /proc/self/fd/N.
int stream_descriptor(const std::string& path) {
  if (path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const std::size_t n = std::strlen(prefix);
    if (path.compare(0, n, prefix) != 0 || path.size() == n || path.size() > n + 9) continue;
    int fd = 0;
    for (std::size_t i = n; i < path.size(); ++i) {
      if (path[i] < '0' || path[i] > '9') return -1;
      fd = fd * 10 + (path[i] - '0');
    }
    return fd;
  }
  return -1;
}

/// dirname and basename of a path that does not end in '/'.
std::pair<std::string, std::string> split_path(const std::string& p) {
  const std::size_t slash = p.find_last_of('/');
  if (slash == std::string::npos) return {".", p};
  return {slash == 0 ? "/" : p.substr(0, slash), p.substr(slash + 1)};
}

/// Writes all of `bytes` to `fd`, retrying after interrupts and short writes; errno on failure.
bool write_all(int fd, const char* bytes, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, bytes, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    bytes += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

OutputPath resolve_output(const std::string& path) {
  OutputPath out;
  out.path = path;
  if (path.empty()) refuse("''", "an empty path names no file");
  out.stream_fd = stream_descriptor(path);
  if (out.stream_fd >= 0) {
    out.target = path;
    out.in_place = out.exists = true;
    return out;
  }
  if (path.back() == '/') refuse(path, "is a folder; give a file's name");
  // follow links of the last component by hand: a dangling link names the file to create
  std::string p = path;
  struct stat st {};
  for (int hops = 0;; ++hops) {
    if (::lstat(p.c_str(), &st) != 0) {
      if (errno == ENOENT) break;
      refuse(path, system_reason(errno));
    }
    if (!S_ISLNK(st.st_mode)) break;
    if (hops == 40) refuse(path, "too many levels of symbolic links");
    struct stat folder {};
    const uid_t me = ::geteuid();
    if (st.st_uid != me && st.st_uid != 0 &&
        (::stat(split_path(p).first.c_str(), &folder) != 0 || folder.st_uid != st.st_uid))
      refuse(path,
             printable(p) + " is a link of user " + std::to_string(st.st_uid) +
                 " in a folder of another user: not followed, so that it cannot point " +
                 "this program at a file it must not write; remove the link or write elsewhere");
    char buf[PATH_MAX];
    const ssize_t n = ::readlink(p.c_str(), buf, sizeof buf - 1);
    if (n < 0) refuse(path, system_reason(errno));
    const std::string link(buf, static_cast<std::size_t>(n));
    p = link.front() == '/' ? link : split_path(p).first + "/" + link;
    if (p.back() == '/') refuse(path, "is a link to a folder (" + printable(link) + ")");
  }
  // the folder with every link in it resolved
  const auto [dir, name] = split_path(p);
  if (name == "." || name == "..") refuse(path, "is a folder; give a file's name");
  char real[PATH_MAX];
  if (!::realpath(dir.c_str(), real))
    refuse(path, "its folder " + printable(dir) + " cannot be used (" + system_reason(errno) + ")");
  struct stat dst {};
  if (::stat(real, &dst) != 0 || !S_ISDIR(dst.st_mode))
    refuse(path, printable(dir) + " is not a folder");
  out.target = std::string(real) + (std::string(real) == "/" ? "" : "/") + name;
  if (::stat(out.target.c_str(), &st) != 0) {
    if (errno != ENOENT) refuse(path, system_reason(errno));
    return out;  // a new file
  }
  out.exists = true;
  out.device = static_cast<unsigned long long>(st.st_dev);
  out.inode = static_cast<unsigned long long>(st.st_ino);
  if (S_ISREG(st.st_mode)) return out;
  if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
    out.in_place = true;
    return out;
  }
  if (S_ISDIR(st.st_mode)) refuse(path, "is a folder; give a file's name");
  if (S_ISBLK(st.st_mode))
    refuse(path,
           "is a block device (a disk): flexframe writes results only to files, "
           "character devices and pipes");
  refuse(path, "is a socket or another special file that results cannot be written to");
}

int open_in_place(const OutputPath& where) {
  if (where.stream_fd >= 0) {
    const int fd = ::dup(where.stream_fd);
    if (fd < 0) refuse(where.path, "cannot be written (" + system_reason(errno) + ")");
    return fd;
  }
  // O_NONBLOCK: a FIFO without a reader fails at once (ENXIO) instead of blocking the open;
  // O_NOFOLLOW and the identity check: the file opened is the device or FIFO resolved, not a
  // link or a file put in its place since
  const int fd =
      ::open(where.target.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0 && errno == ENXIO)
    refuse(where.path, "is a pipe (FIFO) that no process reads; start its reader first");
  if (fd < 0) refuse(where.path, "cannot be opened for writing (" + system_reason(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !(S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) ||
      static_cast<unsigned long long>(st.st_dev) != where.device ||
      static_cast<unsigned long long>(st.st_ino) != where.inode) {
    ::close(fd);
    refuse(where.path, "changed while it was written (it is no longer the device or pipe it was)");
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);  // written as any file from here
  return fd;
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {
  }, sb{};
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

Temporary create_temporary_beside(const std::string& target) {
  const auto [dir, name] = split_path(target);
  std::string folder = dir + "/." + name + ".XXXXXX";
  if (!::mkdtemp(folder.data()))
    refuse(target, "cannot create a file in " + printable(dir) + " (" + system_reason(errno) + ")");
  Temporary t;
  t.path = folder + "/part";
  t.fd = ::open(t.path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (t.fd < 0) {
    const int err = errno;
    ::rmdir(folder.c_str());
    refuse(target, "cannot create a file in " + printable(dir) + " (" + system_reason(err) + ")");
  }
  return t;
}

void remove_temporary(const std::string& path) {
  if (path.empty()) return;
  ::unlink(path.c_str());
  ::rmdir(split_path(path).first.c_str());
}

void rename_durably(int fd, const std::string& from, const std::string& to,
                    const std::string& what) {
  if (fd >= 0 && ::fsync(fd) != 0 && errno != EINVAL)  // EINVAL: a file system without fsync
    refuse(what, "cannot write (" + system_reason(errno) + ")");
  if (std::rename(from.c_str(), to.c_str()) != 0)
    refuse(what, "cannot replace it (" + system_reason(errno) + ")");
  const int dir = ::open(split_path(to).first.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);  // the rename itself: best effort, the file is in place either way
    ::close(dir);
  }
}

OutputFile::OutputFile(const std::string& path) : where_(resolve_output(path)) {
  // a device, a FIFO or a stream gets the bytes when complete: a temporary in the system's
  // temporary folder holds them till then (never a file in /dev)
  const char* tmpdir = std::getenv("TMPDIR");
  const std::string system_tmp = tmpdir && *tmpdir ? tmpdir : "/tmp";
  Temporary t =
      create_temporary_beside(where_.in_place ? system_tmp + "/flexframe-output" : where_.target);
  temporary_ = std::move(t.path);
  fd_ = t.fd;
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
  remove_temporary(temporary_);
}

void OutputFile::write(std::string_view bytes) {
  if (fd_ < 0) refuse(where_.path, "written to after commit()");
  if (!write_all(fd_, bytes.data(), bytes.size()))
    refuse(where_.path, "cannot write (" + system_reason(errno) + ")");
}

void OutputFile::commit() {
  if (fd_ < 0) refuse(where_.path, "committed twice");
  if (!where_.in_place) {
    struct stat old {};
    if (where_.exists && ::stat(where_.target.c_str(), &old) == 0 && S_ISREG(old.st_mode))
      ::fchmod(fd_, old.st_mode & 0777);  // a replaced file keeps its permissions
    rename_durably(fd_, temporary_, where_.target, where_.path);
    ::close(fd_);
    fd_ = -1;
    remove_temporary(temporary_);  // its folder
    temporary_.clear();
    return;
  }
  // in place: copy the bytes, from the start of a device or into the pipe
  const int out = open_in_place(where_);
  if (where_.stream_fd >= 0) std::fflush(nullptr);  // what the program printed comes first
  char buf[1 << 16];
  bool ok = ::lseek(fd_, 0, SEEK_SET) == 0;
  int err = ok ? 0 : errno;
  while (ok) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n < 0) ok = false, err = errno;
      break;
    }
    if (!write_all(out, buf, static_cast<std::size_t>(n))) ok = false, err = errno;
  }
  if (::close(out) != 0 && ok) ok = false, err = errno;
  if (!ok) refuse(where_.path, "cannot write (" + system_reason(err) + ")");
  ::close(fd_);
  fd_ = -1;
}

void write_output_file(const std::string& path, std::string_view bytes) {
  OutputFile f(path);
  f.write(bytes);
  f.commit();
}

}  // namespace flexframe

// flexframe/core/output_file.hpp — what every writer of flexframe does with the path it is given:
// result files, pages, figures, tables and the files of an exported folder alike.
//
//   - An empty path is refused.
//   - Symbolic links are followed, each link of the path: the file a link names is written, and
//     the link stays a link. A link is followed only when it belongs to the caller, to root or to
//     the owner of its folder (the kernel's rule for links in shared folders): a link another
//     user left in a shared folder cannot point flexframe at a file it must not write.
//   - A path that names nothing yet, or a regular file, gets a new file: the bytes go to a
//     temporary beside the target and are renamed onto it once complete. A reader sees the old
//     file or the new one, never a part of either; an existing file is replaced whole, never
//     appended to.
//   - A character device or a FIFO (/dev/null, a terminal, a pipe), and the process's own
//     streams (/dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N), are written in place from
//     their start: never renamed over, never replaced by a file. A FIFO that no process reads is
//     refused at once instead of waiting for a reader that may never come.
//   - A directory, a block device or a socket is refused.
//
// Result files add a lock and their `.incomplete` name to this (results.hpp).
#pragma once

#include <string>
#include <string_view>

namespace flexframe {

/// How a path is written (the rules at the top of this file).
struct OutputPath {
  std::string path;       ///< as given
  std::string target;     ///< the file that holds the output at the end: links followed
  bool in_place = false;  ///< a character device, a FIFO or a standard stream: written directly
  bool exists = false;    ///< target exists already
  unsigned long long device = 0, inode = 0;  ///< the target's, when it exists
  /// The process's own descriptor that a standard-stream path names (1 for /dev/stdout, N for
  /// /dev/fd/N), else -1. It is written through, not reopened: reopening a redirected stdout
  /// would start at its beginning and overwrite what the program printed before.
  int stream_fd = -1;
};

/// Where and how `path` is written. @throws WriteError naming `path`: empty, a directory, a block
/// device, a socket, a loop of links, or a folder that does not exist.
OutputPath resolve_output(const std::string& path);

/// Opens a target written in place for writing (open_in_place(where) of a resolve_output()
/// result): the stream's own descriptor duplicated, or the device or FIFO opened without
/// truncation. @throws WriteError naming the path: a FIFO without a reader, or the system's
/// reason.
int open_in_place(const OutputPath& where);

/// True when both paths name the same existing file (its device and inode, links followed).
bool same_file(const std::string& a, const std::string& b);

/// A file of one writer alone, beside its target.
struct Temporary {
  std::string path;  ///< `<folder of target>/.<name>.XXXXXX/part`
  int fd = -1;       ///< open for reading and writing; the caller closes it
};

/// Makes a Temporary beside `target`: a folder of its own (mkdtemp, mode 0700) holding a new
/// file, so that no two writers, threads or processes, ever share one, and no other user can
/// read it or replace it by a link while it is written; it is used through its descriptor and
/// only renamed by name. @throws WriteError.
Temporary create_temporary_beside(const std::string& target);

/// Removes a Temporary's file (if it is still there) and its folder.
void remove_temporary(const std::string& path);

/// Makes what was written through `fd` durable, renames `from` onto `to` and makes the rename
/// durable (fsync of the file, then of `to`'s folder): after a crash the target is the old file
/// or the whole new one. @throws WriteError naming `what`.
void rename_durably(int fd, const std::string& from, const std::string& to,
                    const std::string& what);

/// A whole file written by the rules above. Its bytes go to a temporary of this writer alone, so
/// concurrent writers of one path never mix: each commit() is one complete file, the last one
/// wins. Destroyed without commit(), it removes the temporary and leaves the target as it was.
class OutputFile {
 public:
  /// @throws WriteError from resolve_output() or when the temporary cannot be created.
  explicit OutputFile(const std::string& path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  /// The temporary's descriptor, for a program that writes the file itself (gnuplot's standard
  /// output): its bytes count as written.
  int descriptor() const { return fd_; }
  const OutputPath& where() const { return where_; }
  /// Appends `bytes` to the temporary. @throws WriteError (disk full, file size limit).
  void write(std::string_view bytes);
  /// Moves the temporary onto the target (a device or a FIFO: copies its bytes there, from the
  /// start). @throws WriteError naming the path and the system's reason.
  void commit();

 private:
  OutputPath where_;
  std::string temporary_;
  int fd_ = -1;
};

/// OutputFile in one call: `bytes` become the whole file at `path`. @throws WriteError.
void write_output_file(const std::string& path, std::string_view bytes);

}  // namespace flexframe

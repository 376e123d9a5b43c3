// A full disk for one process, for enospc_test: an LD_PRELOAD module whose write(2) family fails
// with ENOSPC once a byte budget is spent, for regular files under one folder only (so stdout,
// stderr, pipes and the inputs elsewhere keep working).
//
//   SEMSLAM_TEST_ENOSPC_PREFIX=/abs/folder      only files whose path starts with it count
//   SEMSLAM_TEST_ENOSPC_AFTER_BYTES=N           bytes that may still be written there (default 0)
//
// Like a disk that fills up, the write that crosses the budget is short (the bytes that fit) and
// every later one fails with ENOSPC. Wrapped: write, pwrite, pwrite64, writev, pwritev, sendfile(64),
// copy_file_range, fallocate (what libstdc++'s ofstream, std::filesystem::copy_file and the
// image encoders reach through libc's exported symbols). glibc's stdio (fwrite, fprintf) calls
// its internal write and is not seen: the project's writers use ofstream (core/file_util.cc)
// and encode images in memory first (io/image_io.cc), so every output passes through here.
#undef _FILE_OFFSET_BITS  // the plain and the 64 names are both defined here, each once
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/sendfile.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

#include <atomic>

namespace {

std::atomic<long long> enospc_budget{-1};  // -1: not read yet

long long EnospcBudget() {
  long long b = enospc_budget.load();
  if (b >= 0) return b;
  const char* s = getenv("SEMSLAM_TEST_ENOSPC_AFTER_BYTES");
  b = s != nullptr ? atoll(s) : 0;
  if (b < 0) b = 0;
  long long expected = -1;
  enospc_budget.compare_exchange_strong(expected, b);
  return enospc_budget.load();
}

// True when fd is a regular file under the prefix.
bool EnospcCounts(int fd) {
  const char* prefix = getenv("SEMSLAM_TEST_ENOSPC_PREFIX");
  if (prefix == nullptr || prefix[0] == '\0') return false;
  struct stat st;
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) return false;
  char link[64], path[4096];
  snprintf(link, sizeof(link), "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, sizeof(path) - 1);
  if (n <= 0) return false;
  path[n] = '\0';
  return strncmp(path, prefix, strlen(prefix)) == 0;
}

// How many of `want` bytes fd may write now (0 with errno ENOSPC: none), taken from the budget.
// Files outside the prefix may write everything.
size_t EnospcAllow(int fd, size_t want, bool* limited) {
  *limited = EnospcCounts(fd);
  if (!*limited || want == 0) return want;
  long long left = EnospcBudget();
  for (;;) {
    if (left <= 0) return 0;
    const long long take = static_cast<long long>(want) < left ? static_cast<long long>(want) : left;
    if (enospc_budget.compare_exchange_weak(left, left - take)) return static_cast<size_t>(take);
  }
}

template <typename F>
F EnospcNext(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

size_t IovBytes(const struct iovec* iov, int n) {
  size_t s = 0;
  for (int i = 0; i < n; ++i) s += iov[i].iov_len;
  return s;
}

}  // namespace

extern "C" {

ssize_t write(int fd, const void* buf, size_t count) {
  static auto next = EnospcNext<ssize_t (*)(int, const void*, size_t)>("write");
  bool limited = false;
  const size_t n = EnospcAllow(fd, count, &limited);
  if (limited && n == 0 && count > 0) {
    errno = ENOSPC;
    return -1;
  }
  return next(fd, buf, n);
}

ssize_t pwrite(int fd, const void* buf, size_t count, off_t offset) {
  static auto next = EnospcNext<ssize_t (*)(int, const void*, size_t, off_t)>("pwrite");
  bool limited = false;
  const size_t n = EnospcAllow(fd, count, &limited);
  if (limited && n == 0 && count > 0) {
    errno = ENOSPC;
    return -1;
  }
  return next(fd, buf, n, offset);
}

ssize_t pwrite64(int fd, const void* buf, size_t count, off64_t offset) {
  static auto next = EnospcNext<ssize_t (*)(int, const void*, size_t, off64_t)>("pwrite64");
  bool limited = false;
  const size_t n = EnospcAllow(fd, count, &limited);
  if (limited && n == 0 && count > 0) {
    errno = ENOSPC;
    return -1;
  }
  return next(fd, buf, n, offset);
}

// A vector write that does not fit is cut to what fits, written with write().
ssize_t writev(int fd, const struct iovec* iov, int iovcnt) {
  static auto next = EnospcNext<ssize_t (*)(int, const struct iovec*, int)>("writev");
  const size_t total = IovBytes(iov, iovcnt);
  bool limited = false;
  const size_t n = EnospcAllow(fd, total, &limited);
  if (!limited || n == total) return next(fd, iov, iovcnt);
  if (n == 0) {
    errno = ENOSPC;
    return -1;
  }
  static auto plain = EnospcNext<ssize_t (*)(int, const void*, size_t)>("write");
  size_t done = 0;
  for (int i = 0; i < iovcnt && done < n; ++i) {
    const size_t part = iov[i].iov_len < n - done ? iov[i].iov_len : n - done;
    const ssize_t w = plain(fd, iov[i].iov_base, part);
    if (w < 0) return done > 0 ? static_cast<ssize_t>(done) : -1;
    done += static_cast<size_t>(w);
    if (static_cast<size_t>(w) < part) break;
  }
  return static_cast<ssize_t>(done);
}

ssize_t pwritev(int fd, const struct iovec* iov, int iovcnt, off_t offset) {
  static auto next = EnospcNext<ssize_t (*)(int, const struct iovec*, int, off_t)>("pwritev");
  bool limited = false;
  const size_t total = IovBytes(iov, iovcnt);
  if (EnospcAllow(fd, total, &limited) < total && limited) {
    errno = ENOSPC;  // all or nothing: nothing here uses it for outputs
    return -1;
  }
  return next(fd, iov, iovcnt, offset);
}

ssize_t sendfile(int out_fd, int in_fd, off_t* offset, size_t count) {
  static auto next = EnospcNext<ssize_t (*)(int, int, off_t*, size_t)>("sendfile");
  bool limited = false;
  const size_t n = EnospcAllow(out_fd, count, &limited);
  if (limited && n == 0 && count > 0) {
    errno = ENOSPC;
    return -1;
  }
  return next(out_fd, in_fd, offset, n);
}

ssize_t copy_file_range(int fd_in, off64_t* off_in, int fd_out, off64_t* off_out, size_t len, unsigned int flags) {
  static auto next = EnospcNext<ssize_t (*)(int, off64_t*, int, off64_t*, size_t, unsigned int)>("copy_file_range");
  bool limited = false;
  const size_t n = EnospcAllow(fd_out, len, &limited);
  if (limited && n == 0 && len > 0) {
    errno = ENOSPC;
    return -1;
  }
  return next(fd_in, off_in, fd_out, off_out, n, flags);
}

ssize_t sendfile64(int out_fd, int in_fd, off64_t* offset, size_t count) {
  static auto next = EnospcNext<ssize_t (*)(int, int, off64_t*, size_t)>("sendfile64");
  bool limited = false;
  const size_t n = EnospcAllow(out_fd, count, &limited);
  if (limited && n == 0 && count > 0) {
    errno = ENOSPC;
    return -1;
  }
  return next(out_fd, in_fd, offset, n);
}

int fallocate(int fd, int mode, off_t offset, off_t len) {
  static auto next = EnospcNext<int (*)(int, int, off_t, off_t)>("fallocate");
  if (EnospcCounts(fd) && EnospcBudget() < static_cast<long long>(len)) {
    errno = ENOSPC;
    return -1;
  }
  return next(fd, mode, offset, len);
}

}  // extern "C"

#include "tensor/h5_checked_reader.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

thread_local std::string g_heap_complaint;

uint64_t decode_le(const uint8_t* p, unsigned n) {
  uint64_t v = 0;
  for (unsigned i = 0; i < n; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

// The driver's file: HDF5's public part first (HDF5 fills it in), then ours.
struct CheckedFile {
  H5FD_t pub;
  int fd = -1;
  haddr_t eoa = 0;
  haddr_t eof = 0;
  dev_t device = 0;
  ino_t inode = 0;
  unsigned size_of_lengths = 8;  // from the superblock once it has been read
  // A global heap collection larger than libhdf5's first, speculative read: libhdf5 reads the
  // rest separately (at the address where the first part ended), so the collection is checked
  // once its parts are together. Empty when none is pending.
  haddr_t pending_end = 0;
  std::vector<uint8_t> pending;
};

H5FD_t* checked_open(const char* name, unsigned flags, hid_t, haddr_t maxaddr) {
  if ((flags & H5F_ACC_RDWR) || !name || maxaddr == 0 || maxaddr == HADDR_UNDEF) return nullptr;  // read-only driver
  const int fd = ::open(name, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return nullptr;
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return nullptr;
  }
  auto* f = new CheckedFile();
  f->fd = fd;
  f->eof = static_cast<haddr_t>(st.st_size);
  f->device = st.st_dev;
  f->inode = st.st_ino;
  return &f->pub;
}

herr_t checked_close(H5FD_t* file) {
  auto* f = reinterpret_cast<CheckedFile*>(file);
  const int rc = ::close(f->fd);
  delete f;
  return rc == 0 ? 0 : -1;
}

int checked_cmp(const H5FD_t* a, const H5FD_t* b) {
  const auto* x = reinterpret_cast<const CheckedFile*>(a);
  const auto* y = reinterpret_cast<const CheckedFile*>(b);
  if (x->device != y->device) return x->device < y->device ? -1 : 1;
  if (x->inode != y->inode) return x->inode < y->inode ? -1 : 1;
  return 0;
}

herr_t checked_query(const H5FD_t*, unsigned long* flags) {
  // Raw-data sieving only. No metadata accumulation: it could hand us a heap collection in
  // pieces, and the check needs each collection's bytes from its start.
  if (flags) *flags = H5FD_FEAT_DATA_SIEVE;
  return 0;
}

haddr_t checked_get_eoa(const H5FD_t* file, H5FD_mem_t) { return reinterpret_cast<const CheckedFile*>(file)->eoa; }

herr_t checked_set_eoa(H5FD_t* file, H5FD_mem_t, haddr_t addr) {
  reinterpret_cast<CheckedFile*>(file)->eoa = addr;
  return 0;
}

haddr_t checked_get_eof(const H5FD_t* file, H5FD_mem_t) { return reinterpret_cast<const CheckedFile*>(file)->eof; }

herr_t checked_get_handle(H5FD_t* file, hid_t, void** handle) {
  if (!handle) return -1;
  *handle = &reinterpret_cast<CheckedFile*>(file)->fd;
  return 0;
}

// Remembers the superblock's size of lengths (byte 14 of a version 0/1 superblock, byte 10 of
// version 2/3) when HDF5 reads it.
void note_superblock(CheckedFile* f, const uint8_t* p, size_t len) {
  static const uint8_t kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  if (len < 11 || std::memcmp(p, kSignature, 8) != 0) return;
  const unsigned at = p[8] < 2 ? 14 : 10;
  if (len > at && (p[at] == 2 || p[at] == 4 || p[at] == 8)) f->size_of_lengths = p[at];
}

herr_t checked_read(H5FD_t* file, H5FD_mem_t type, hid_t, haddr_t addr, size_t size, void* buffer) {
  auto* f = reinterpret_cast<CheckedFile*>(file);
  if (addr == HADDR_UNDEF || addr + size < addr || addr + size > f->eoa) return -1;
  auto* out = static_cast<uint8_t*>(buffer);
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(f->fd, out + done, size - done, static_cast<off_t>(addr + done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return -1;
    if (n == 0) {  // past the end of the file: zeros, as HDF5's own drivers give
      std::memset(out + done, 0, size - done);
      break;
    }
    done += static_cast<size_t>(n);
  }
  if (type == H5FD_MEM_SUPER) note_superblock(f, out, size);
  // libhdf5 reads a global heap collection as raw data (H5F_block_read maps GHEAP to DRAW).
  if (type != H5FD_MEM_DRAW && type != H5FD_MEM_GHEAP) return 0;
  const uint8_t* collection = nullptr;
  size_t collection_len = 0;
  haddr_t collection_addr = addr;
  if (size >= 4 && std::memcmp(out, "GCOL", 4) == 0) {
    collection = out;
    collection_len = size;
    f->pending.clear();
    const unsigned L = f->size_of_lengths;
    if (size >= 8 + L && decode_le(out + 8, L) > size) {  // the speculative first part
      f->pending.assign(out, out + size);
      f->pending_end = addr + size;
      return 0;
    }
  } else if (!f->pending.empty() && addr == f->pending_end) {  // the rest of a pending collection
    f->pending.insert(f->pending.end(), out, out + size);
    collection = f->pending.data();
    collection_len = f->pending.size();
    collection_addr = f->pending_end - (f->pending.size() - size);
  }
  if (!collection) return 0;
  std::string problem = global_heap_problem(collection, collection_len, f->size_of_lengths);
  f->pending.clear();
  if (!problem.empty()) {
    g_heap_complaint =
        "the global heap collection at byte " + std::to_string(collection_addr) + " is corrupt (" + problem + ")";
    return -1;
  }
  return 0;
}

herr_t checked_write(H5FD_t*, H5FD_mem_t, hid_t, haddr_t, size_t, const void*) { return -1; }  // read-only

hid_t register_driver() {
  static H5FD_class_t cls = [] {
    H5FD_class_t c;
    std::memset(&c, 0, sizeof c);
    c.name = "deepgesture-checked-read";
    c.maxaddr = static_cast<haddr_t>(INT64_MAX);
    c.fc_degree = H5F_CLOSE_WEAK;
    c.open = checked_open;
    c.close = checked_close;
    c.cmp = checked_cmp;
    c.query = checked_query;
    c.get_eoa = checked_get_eoa;
    c.set_eoa = checked_set_eoa;
    c.get_eof = checked_get_eof;
    c.get_handle = checked_get_handle;
    c.read = checked_read;
    c.write = checked_write;
    const H5FD_mem_t map[H5FD_MEM_NTYPES] = H5FD_FLMAP_DICHOTOMY;
    std::memcpy(c.fl_map, map, sizeof map);
    return c;
  }();
  static const hid_t id = H5FDregister(&cls);
  return id;
}

}  // namespace

std::string global_heap_problem(const uint8_t* p, size_t len, unsigned L) {
  // Layout (HDF5 file format, "Global Heap Collection"): "GCOL", version 1, 3 reserved bytes,
  // the collection's size (L bytes, counting this header); then objects, each: index (2),
  // reference count (2), reserved (4), size (L), data padded to 8 bytes. Index 0 is the free
  // space, whose size counts its own header. This mirrors libhdf5 1.10.8's decoder
  // (H5HG__cache_heap_deserialize) and refuses what would make it loop or read past the end.
  const size_t header = 8 + L, object_header = 8 + L;
  if (len < header) return "";  // HDF5 reads more before decoding
  if (p[4] != 1) return "";     // HDF5 refuses other versions itself
  const uint64_t size = decode_le(p + 8, L);
  if (size < header) return "its size " + std::to_string(size) + " is smaller than its header";
  if (size > len) return "";  // the speculative first read; the full one is checked
  uint64_t at = header;
  while (at < size) {
    const uint64_t left = size - at;
    if (left < object_header) break;  // a tail too small for an object: free space
    const unsigned index = static_cast<unsigned>(decode_le(p + at, 2));
    const uint64_t object_size = decode_le(p + at + 8, L);
    uint64_t need;
    if (index > 0) {
      if (object_size > left - object_header)
        return "object " + std::to_string(index) + " at offset " + std::to_string(at) + " claims " +
               std::to_string(object_size) + " bytes, past the collection's end";
      need = object_header + ((object_size + 7) & ~uint64_t{7});
      if (need > left) need = left;  // alignment padding cut by the end: nothing follows
    } else {
      need = object_size;  // the free space, its header included
      if (need == 0 || need > left)
        return "its free space at offset " + std::to_string(at) + " has size " + std::to_string(object_size) +
               (need == 0 ? " (libhdf5 would loop forever)" : ", past the collection's end");
      // libhdf5 writes no free-space object too small for its own header; a string referring to
      // one would make H5HG_read copy (size - header) bytes, i.e. nearly 2^64.
      if (need < object_header)
        return "its free space at offset " + std::to_string(at) + " has size " + std::to_string(object_size) +
               ", smaller than its own header";
    }
    at += need;
  }
  return "";
}

int64_t checked_read_fapl() {
  const hid_t driver = register_driver();
  DG_CHECK(driver >= 0, "HDF5: cannot register the checking file driver");
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  DG_CHECK(fapl >= 0 && H5Pset_driver(fapl, driver, nullptr) >= 0, "HDF5: cannot select the checking file driver");
  return fapl;
}

std::string take_heap_complaint() {
  std::string s;
  s.swap(g_heap_complaint);
  return s;
}

DG_NAMESPACE_END

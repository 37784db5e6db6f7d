#include "tensor/h5_checked_reader.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <vector>

#include "tensor/error.hpp"
#include "tensor/h5_object_header_check.hpp"

DG_NAMESPACE_BEGIN

namespace {

thread_local std::string g_complaint;  // why the driver last refused a read



// The driver's file: HDF5's public part first (HDF5 fills it in), then ours.
struct CheckedFile {
  H5FD_t pub;
  int fd = -1;
  haddr_t eoa = 0;
  haddr_t eof = 0;
  dev_t device = 0;
  ino_t inode = 0;
  H5FieldSizes sizes;  // from the superblock once it has been read
  // A global heap collection larger than libhdf5's first, speculative read: libhdf5 reads the
  // rest separately (at the address where the first part ended), so the collection is checked
  // once its parts are together. Empty when none is pending.
  haddr_t pending_end = 0;
  std::vector<uint8_t> pending;
  // The same for an object header whose first chunk is larger than libhdf5's first read.
  haddr_t header_pending_end = 0;
  std::vector<uint8_t> header_pending;
  // Continuation chunks announced by the object headers checked so far: libhdf5 reads a
  // header's start before the chunks it points to, and only then can a read be told apart
  // from a header's start.
  std::vector<HeaderChunkRef> continuations;
  // The global heap collections checked so far: address -> object sizes by index. An attribute's
  // references are checked against them when the attribute is (loading a collection not seen yet).
  std::map<uint64_t, std::vector<uint64_t>> heap_objects;
};

// "" when the collection holds the object a value refers to at the size libhdf5 allocates for
// it, else what is wrong.
std::string heap_reference_problem(const HeapReference& r, const std::vector<uint64_t>& objects) {
  const uint64_t size = r.index < objects.size() ? objects[r.index] : kNoHeapObject;
  if (size == r.bytes) return "";
  return r.owner + " refers to object " + std::to_string(r.index) + " of the global heap collection at byte " +
         std::to_string(r.collection) + ", which " +
         (size == kNoHeapObject ? std::string("it does not hold")
                                : "holds " + std::to_string(size) + " bytes, not the value's " + std::to_string(r.bytes));
}

bool check_heap_reference(const HeapReference& r, const std::vector<uint64_t>& objects) {
  g_complaint = heap_reference_problem(r, objects);
  return g_complaint.empty();
}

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

// Remembers the superblock's sizes of offsets and lengths (bytes 13 and 14 of a version 0/1
// superblock, 9 and 10 of version 2/3) when HDF5 reads it.
void note_superblock(CheckedFile* f, const uint8_t* p, size_t len) {
  static const uint8_t kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  if (len < 11 || std::memcmp(p, kSignature, 8) != 0) return;
  const unsigned at = p[8] < 2 ? 13 : 9;
  const auto valid = [](unsigned w) { return w == 2 || w == 4 || w == 8; };
  if (len > at + 1 && valid(p[at]) && valid(p[at + 1])) f->sizes = {p[at], p[at + 1]};
}

// Reads `n` bytes at `offset`; past the end of the file is an error (false).
bool read_fully(int fd, uint8_t* out, size_t n, uint64_t offset) {
  size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd, out + done, n - done, static_cast<off_t>(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    done += static_cast<size_t>(r);
  }
  return true;
}

// Reads and checks the global heap collection at byte `addr` straight from the file: "" with
// its objects' sizes, or why it is not a sound collection ("where the file holds none", "which
// ..."). Memory: the collection, at most the file's size.
std::string collection_problem_at(int fd, uint64_t eof, uint64_t addr, unsigned L, std::vector<uint64_t>* objects) {
  uint8_t head[16] = {};
  if (addr >= eof || eof - addr < 8 + L || !read_fully(fd, head, 8 + L, addr) || std::memcmp(head, "GCOL", 4) != 0)
    return "where the file holds none";
  const uint64_t size = le_field(head + 8, L);
  if (size > eof - addr) return "which claims " + std::to_string(size) + " bytes, past the file's end";
  std::vector<uint8_t> bytes(static_cast<size_t>(std::max<uint64_t>(size, 8 + L)));
  std::memcpy(bytes.data(), head, 8 + L);
  if (size > 8 + L && !read_fully(fd, bytes.data() + 8 + L, size - 8 - L, addr + 8 + L)) return "which cannot be read";
  const std::string problem = global_heap_problem(bytes.data(), bytes.size(), L, objects);
  return problem.empty() ? "" : "which is corrupt (" + problem + ")";
}

// The collection an attribute's value refers to, checked when the attribute is: libhdf5 reads
// it only when it converts the value, after allocating what the value claims (up to 4 GiB).
// False, with the complaint set, when it is not a sound collection.
bool load_collection(CheckedFile* f, const HeapReference& r) {
  std::vector<uint64_t> objects;
  const std::string problem = collection_problem_at(f->fd, f->eof, r.collection, f->sizes.lengths, &objects);
  if (!problem.empty()) {
    g_complaint = r.owner + " refers to the global heap collection at byte " + std::to_string(r.collection) + ", " + problem;
    return false;
  }
  f->heap_objects[r.collection] = std::move(objects);
  return true;
}

// Checks an object header chunk (H5FD_MEM_OHDR) before libhdf5 decodes it: false, with the
// complaint set, to refuse the read.
bool check_header_read(CheckedFile* f, haddr_t addr, const uint8_t* out, size_t size) {
  const uint8_t* chunk = out;
  size_t chunk_len = size;
  haddr_t chunk_addr = addr;
  HeaderChunkKind kind = HeaderChunkKind::Start;
  bool creation_order = false;
  if (!f->header_pending.empty() && addr == f->header_pending_end) {  // the rest of a pending first chunk
    f->header_pending.insert(f->header_pending.end(), out, out + size);
    chunk = f->header_pending.data();
    chunk_len = f->header_pending.size();
    chunk_addr = f->header_pending_end - (chunk_len - size);
  } else {
    f->header_pending.clear();
    for (const HeaderChunkRef& c : f->continuations)
      if (c.address == addr) {
        kind = c.kind;
        creation_order = c.creation_order;
        break;
      }
  }
  HeaderChunkVerdict v = check_object_header_chunk(chunk, chunk_len, kind, creation_order, f->sizes);
  if (v.problem.empty() && v.needed > chunk_len && chunk == out) {  // the speculative first part
    f->header_pending.assign(out, out + size);
    f->header_pending_end = addr + size;
    return true;
  }
  f->header_pending.clear();
  if (!v.problem.empty()) {
    g_complaint = "the object header chunk at byte " + std::to_string(chunk_addr) + " is corrupt (" + v.problem + ")";
    return false;
  }
  for (const HeaderChunkRef& c : v.continuations) {
    bool known = false;
    for (const HeaderChunkRef& k : f->continuations) known = known || k.address == c.address;
    if (!known) f->continuations.push_back(c);
  }
  for (const HeapReference& r : v.heap_references) {
    auto heap = f->heap_objects.find(r.collection);
    if (heap == f->heap_objects.end()) {
      if (!load_collection(f, r)) return false;
      heap = f->heap_objects.find(r.collection);
    }
    if (!check_heap_reference(r, heap->second)) return false;
  }
  return true;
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
  if (type == H5FD_MEM_OHDR) return check_header_read(f, addr, out, size) ? 0 : -1;
  // libhdf5 reads a global heap collection as raw data (H5F_block_read maps GHEAP to DRAW).
  if (type != H5FD_MEM_DRAW && type != H5FD_MEM_GHEAP) return 0;
  const uint8_t* collection = nullptr;
  size_t collection_len = 0;
  haddr_t collection_addr = addr;
  if (size >= 4 && std::memcmp(out, "GCOL", 4) == 0) {
    collection = out;
    collection_len = size;
    f->pending.clear();
    const unsigned L = f->sizes.lengths;
    if (size >= 8 + L && le_field(out + 8, L) > size) {  // the speculative first part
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
  std::vector<uint64_t> objects;
  std::string problem = global_heap_problem(collection, collection_len, f->sizes.lengths, &objects);
  f->pending.clear();
  if (!problem.empty()) {
    g_complaint =
        "the global heap collection at byte " + std::to_string(collection_addr) + " is corrupt (" + problem + ")";
    return -1;
  }
  f->heap_objects[collection_addr] = std::move(objects);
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

std::string global_heap_problem(const uint8_t* p, size_t len, unsigned L, std::vector<uint64_t>* object_sizes) {
  // Layout (HDF5 file format, "Global Heap Collection"): "GCOL", version 1, 3 reserved bytes,
  // the collection's size (L bytes, counting this header); then objects, each: index (2),
  // reference count (2), reserved (4), size (L), data padded to 8 bytes. Index 0 is the free
  // space, whose size counts its own header. This mirrors libhdf5 1.10.8's decoder
  // (H5HG__cache_heap_deserialize) and refuses what would make it loop or read past the end.
  const size_t header = 8 + L, object_header = 8 + L;
  if (len < header) return "";  // HDF5 reads more before decoding
  if (p[4] != 1) return "";     // HDF5 refuses other versions itself
  const uint64_t size = le_field(p + 8, L);
  if (size < header) return "its size " + std::to_string(size) + " is smaller than its header";
  if (size > len) return "";  // the speculative first read; the full one is checked
  uint64_t at = header;
  while (at < size) {
    const uint64_t left = size - at;
    if (left < object_header) break;  // a tail too small for an object: free space
    const unsigned index = static_cast<unsigned>(le_field(p + at, 2));
    const uint64_t object_size = le_field(p + at + 8, L);
    uint64_t need;
    if (index > 0) {
      if (object_size > left - object_header)
        return "object " + std::to_string(index) + " at offset " + std::to_string(at) + " claims " +
               std::to_string(object_size) + " bytes, past the collection's end";
      need = object_header + ((object_size + 7) & ~uint64_t{7});
      if (need > left) need = left;  // alignment padding cut by the end: nothing follows
      if (object_sizes) {
        if (object_sizes->size() <= index) object_sizes->resize(index + 1, kNoHeapObject);
        (*object_sizes)[index] = object_size;
      }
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

std::string variable_length_values_problem(const std::string& filename, uint64_t offset, uint64_t count,
                                          H5FieldSizes sizes, uint64_t base_size) {
  struct Fd {
    int fd;
    ~Fd() {
      if (fd >= 0) ::close(fd);
    }
  } file{::open(filename.c_str(), O_RDONLY | O_CLOEXEC)};
  struct stat st;
  if (file.fd < 0 || ::fstat(file.fd, &st) != 0) return "cannot open the file to check its values";
  const uint64_t eof = static_cast<uint64_t>(st.st_size), width = 4 + sizes.offsets + 4;
  if (offset > eof || count > (eof - offset) / width)
    return std::to_string(count) + " values of " + std::to_string(width) + " bytes at byte " + std::to_string(offset) +
           " run past the file's end";
  std::vector<uint8_t> raw(static_cast<size_t>(count * width));
  if (!raw.empty() && !read_fully(file.fd, raw.data(), raw.size(), offset)) return "its values cannot be read";
  std::map<uint64_t, std::vector<uint64_t>> collections;
  for (uint64_t i = 0; i < count; ++i) {
    HeapReference r;
    std::string problem = read_heap_reference(raw.data() + i * width, sizes, base_size, "value " + std::to_string(i), &r);
    if (!problem.empty()) return problem;
    if (r.collection == 0) continue;  // the empty value
    auto c = collections.find(r.collection);
    if (c == collections.end()) {
      std::vector<uint64_t> objects;
      problem = collection_problem_at(file.fd, eof, r.collection, sizes.lengths, &objects);
      if (!problem.empty())
        return r.owner + " refers to the global heap collection at byte " + std::to_string(r.collection) + ", " + problem;
      c = collections.emplace(r.collection, std::move(objects)).first;
    }
    problem = heap_reference_problem(r, c->second);
    if (!problem.empty()) return problem;
  }
  return "";
}

std::string take_read_complaint() {
  std::string s;
  s.swap(g_complaint);
  return s;
}

DG_NAMESPACE_END

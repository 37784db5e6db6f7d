#include "tensor/torch_file.hpp"

#include <zip.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

float half_to_float(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000) << 16;
  uint32_t exp = (h >> 10) & 0x1f, mant = h & 0x3ff, bits;
  if (exp == 0x1f) {
    bits = sign | 0x7f800000u | (mant << 13);  // inf / NaN
  } else if (exp == 0) {
    if (mant == 0) {
      bits = sign;
    } else {  // subnormal: normalise
      int e = -1;
      do {
        ++e;
        mant <<= 1;
      } while (!(mant & 0x400));
      bits = sign | uint32_t(127 - 15 - e) << 23 | (mant & 0x3ff) << 13;
    }
  } else {
    bits = sign | (exp + 127 - 15) << 23 | mant << 13;
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

// Element k of a little-endian buffer of dtype t, as real.
real element(const unsigned char* b, TorchDType t, int64_t k) {
  const unsigned char* p = b + k * torch_dtype_size(t);
  switch (t) {
    case TorchDType::Float32: { float v; std::memcpy(&v, p, 4); return static_cast<real>(v); }
    case TorchDType::Float64: { double v; std::memcpy(&v, p, 8); return static_cast<real>(v); }
    case TorchDType::Float16: { uint16_t v; std::memcpy(&v, p, 2); return static_cast<real>(half_to_float(v)); }
    case TorchDType::BFloat16: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      const uint32_t bits = uint32_t(v) << 16;
      float f;
      std::memcpy(&f, &bits, 4);
      return static_cast<real>(f);
    }
    case TorchDType::Int64: { int64_t v; std::memcpy(&v, p, 8); return static_cast<real>(v); }
    case TorchDType::Int32: { int32_t v; std::memcpy(&v, p, 4); return static_cast<real>(v); }
    case TorchDType::Int16: { int16_t v; std::memcpy(&v, p, 2); return static_cast<real>(v); }
    case TorchDType::Int8: return static_cast<real>(static_cast<int8_t>(*p));
    case TorchDType::UInt8: return static_cast<real>(*p);
    case TorchDType::Bool: return *p ? real(1) : real(0);
  }
  return 0;
}

// Every storage the object tree references, by key (the legacy format needs their dtypes to
// walk its data records). Depth-limited: a hostile pickle may nest deeply or build cycles.
void collect_storages(const PyValue& v, std::map<std::string, TorchTensorRef>& out, int depth, const std::string& what) {
  DG_CHECK(depth < 64, what, ": the pickled object nests more than 64 levels deep");
  if ((v.kind == PyValue::Kind::Tensor || v.kind == PyValue::Kind::Storage) && v.tensor) {
    auto [it, fresh] = out.emplace(v.tensor->storage_key, *v.tensor);
    DG_CHECK(fresh || (it->second.dtype == v.tensor->dtype && it->second.storage_numel == v.tensor->storage_numel),
             what, ": storage '", v.tensor->storage_key, "' is described twice with different types or sizes");
  } else if (v.items) {
    for (const PyValue& x : *v.items) collect_storages(x, out, depth + 1, what);
  } else if (v.entries) {
    for (const auto& [k, x] : *v.entries) collect_storages(x, out, depth + 1, what);
  }
}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};

}  // namespace

struct TorchFile::Impl {
  std::string path;
  PyValue root;
  // zip
  zip_t* zip = nullptr;
  std::string prefix;  // "<archive>/"
  // legacy: file offset of each storage's first element
  std::unique_ptr<std::FILE, FileCloser> file;
  std::map<std::string, int64_t> legacy_offsets;

  ~Impl() {
    if (zip) zip_discard(zip);
  }

  std::string zip_error_text() const {
    return zip ? zip_strerror(zip) : "";
  }

  // The whole of one zip entry.
  std::vector<unsigned char> zip_entry(const std::string& name) const {
    const zip_int64_t idx = zip_name_locate(zip, name.c_str(), 0);
    DG_CHECK(idx >= 0, path, ": the archive has no entry '", name, "'");
    zip_stat_t st;
    DG_CHECK(zip_stat_index(zip, idx, 0, &st) == 0, path, ": cannot read the entry '", name, "': ", zip_error_text());
    DG_CHECK(st.size < (uint64_t(1) << 31), path, ": entry '", name, "' is ", st.size, " bytes, too large for a pickle");
    std::vector<unsigned char> buf(st.size);
    read_zip(name, 0, buf.data(), buf.size());
    return buf;
  }

  // nbytes from byte `offset` of entry `name`.
  void read_zip(const std::string& name, uint64_t offset, unsigned char* dst, uint64_t nbytes) const {
    const zip_int64_t idx = zip_name_locate(zip, name.c_str(), 0);
    DG_CHECK(idx >= 0, path, ": the archive has no entry '", name, "'");
    zip_stat_t st;
    DG_CHECK(zip_stat_index(zip, idx, 0, &st) == 0, path, ": cannot read the entry '", name, "': ", zip_error_text());
    DG_CHECK((st.valid & ZIP_STAT_SIZE) && offset + nbytes <= st.size, path, ": entry '", name, "' holds ", st.size,
             " bytes, but ", offset + nbytes, " are needed (a truncated or inconsistent checkpoint)");
    zip_file_t* zf = zip_fopen_index(zip, idx, 0);
    DG_CHECK(zf, path, ": cannot open the entry '", name, "': ", zip_error_text());
    struct Close {
      zip_file_t* f;
      ~Close() { zip_fclose(f); }
    } close{zf};
    if (offset > 0) {
      if (zip_fseek(zf, static_cast<zip_int64_t>(offset), SEEK_SET) != 0) {
        // Compressed entries cannot seek (torch stores, but a re-zipped file may deflate).
        std::vector<unsigned char> skip(1 << 16);
        for (uint64_t left = offset; left > 0;) {
          const uint64_t k = std::min<uint64_t>(left, skip.size());
          DG_CHECK(zip_fread(zf, skip.data(), k) == static_cast<zip_int64_t>(k), path, ": entry '", name, "' is truncated");
          left -= k;
        }
      }
    }
    for (uint64_t done = 0; done < nbytes;) {
      const zip_int64_t got = zip_fread(zf, dst + done, nbytes - done);
      DG_CHECK(got > 0, path, ": entry '", name, "' is truncated or corrupt (", zip_file_strerror(zf), ")");
      done += static_cast<uint64_t>(got);
    }
  }

  void read_storage(const TorchTensorRef& t, uint64_t byte_offset, unsigned char* dst, uint64_t nbytes) const {
    if (zip) {
      read_zip(prefix + "data/" + t.storage_key, byte_offset, dst, nbytes);
      return;
    }
    auto it = legacy_offsets.find(t.storage_key);
    DG_CHECK(it != legacy_offsets.end(), path, ": storage '", t.storage_key, "' has no data record");
    DG_CHECK(fseeko(file.get(), static_cast<off_t>(it->second + static_cast<int64_t>(byte_offset)), SEEK_SET) == 0 &&
                 std::fread(dst, 1, nbytes, file.get()) == nbytes,
             path, ": storage '", t.storage_key, "' is truncated");
  }

  void open_zip() {
    int err = 0;
    zip = zip_open(path.c_str(), ZIP_RDONLY, &err);
    if (!zip) {
      zip_error_t ze;
      zip_error_init_with_code(&ze, err);
      const std::string msg = zip_error_strerror(&ze);
      zip_error_fini(&ze);
      DG_FAIL(path, ": not a readable zip archive (", msg, ")");
    }
    DG_CHECK(zip_get_num_entries(zip, 0) > 0, path, ": the zip archive is empty");
    // Every entry sits under one folder, named after the file stem or "archive".
    const char* first = zip_get_name(zip, 0, 0);
    DG_CHECK(first, path, ": cannot read the archive's first entry name");
    const std::string name0 = first;
    const size_t slash = name0.find('/');
    DG_CHECK(slash != std::string::npos && slash > 0, path, ": entry '", name0,
             "' is not inside an archive folder; not a PyTorch checkpoint");
    prefix = name0.substr(0, slash + 1);
    DG_CHECK(zip_name_locate(zip, (prefix + "data.pkl").c_str(), 0) >= 0, path, ": no ", prefix,
             "data.pkl; not a PyTorch checkpoint");
    const std::vector<unsigned char> pkl = zip_entry(prefix + "data.pkl");
    root = unpickle(pkl.data(), pkl.size(), path + ": " + prefix + "data.pkl");
    // Each storage entry must hold exactly its elements.
    std::map<std::string, TorchTensorRef> storages;
    collect_storages(root, storages, 0, path);
    for (const auto& [key, t] : storages) {
      const std::string entry = prefix + "data/" + key;
      const zip_int64_t idx = zip_name_locate(zip, entry.c_str(), 0);
      DG_CHECK(idx >= 0, path, ": the archive has no entry '", entry, "' for a storage the pickle uses");
      zip_stat_t st;
      DG_CHECK(zip_stat_index(zip, idx, 0, &st) == 0 && (st.valid & ZIP_STAT_SIZE), path, ": cannot stat '", entry, "'");
      DG_CHECK(st.size == static_cast<uint64_t>(t.storage_numel * torch_dtype_size(t.dtype)), path, ": entry '", entry,
               "' holds ", st.size, " bytes, but its storage is ", t.storage_numel, " ", torch_dtype_name(t.dtype),
               " elements");
    }
  }

  void open_legacy(int64_t file_size) {
    // The pickles come first and are small next to the data: parse from a head buffer, and
    // grow it only if a pickle runs past its end.
    size_t head = static_cast<size_t>(std::min<int64_t>(file_size, int64_t(16) << 20));
    for (;;) {
      std::vector<unsigned char> buf(head);
      std::rewind(file.get());
      DG_CHECK(std::fread(buf.data(), 1, head, file.get()) == head, path, ": read error");
      try {
        parse_legacy(buf, file_size);
        return;
      } catch (const Error&) {
        if (static_cast<int64_t>(head) >= file_size) throw;
        head = static_cast<size_t>(std::min<int64_t>(file_size, int64_t(head) * 4));
      }
    }
  }

  void parse_legacy(const std::vector<unsigned char>& buf, int64_t file_size) {
    size_t pos = 0;
    auto next = [&](const char* what) {
      size_t used = 0;
      PyValue v = unpickle(buf.data() + pos, buf.size() - pos, path + ": legacy " + what, &used);
      pos += used;
      return v;
    };
    const PyValue magic = next("magic number");
    static const unsigned char kMagic[] = {0x6c, 0xfc, 0x9c, 0x46, 0xf9, 0x20, 0x6a, 0xa8, 0x50, 0x19};
    DG_CHECK(magic.kind == PyValue::Kind::Bytes && magic.s.size() == sizeof kMagic &&
                 std::memcmp(magic.s.data(), kMagic, sizeof kMagic) == 0,
             path, ": starts with a pickle but not PyTorch's magic number; not a PyTorch checkpoint");
    const PyValue proto = next("protocol version");
    DG_CHECK(proto.kind == PyValue::Kind::Int && proto.i == 1001, path, ": legacy protocol version ", proto.describe(),
             " (only 1001 is known)");
    const PyValue sys = next("sys_info");
    const PyValue* le = sys.get("little_endian");
    DG_CHECK(le && le->kind == PyValue::Kind::Bool && le->b, path, ": written on a big-endian machine; not supported");
    root = next("object");
    const PyValue keys = next("storage keys");
    DG_CHECK(keys.kind == PyValue::Kind::List, path, ": the legacy storage key list is ", keys.describe());
    std::map<std::string, TorchTensorRef> storages;
    collect_storages(root, storages, 0, path);
    int64_t off = static_cast<int64_t>(pos);
    for (const PyValue& k : *keys.items) {
      DG_CHECK(k.is_string(), path, ": a legacy storage key is ", k.describe());
      auto it = storages.find(k.s);
      DG_CHECK(it != storages.end(), path, ": legacy storage '", k.s, "' is not used by the object");
      unsigned char count_bytes[8];
      DG_CHECK(off + 8 <= file_size && fseeko(file.get(), off, SEEK_SET) == 0 &&
                   std::fread(count_bytes, 1, 8, file.get()) == 8,
               path, ": truncated before the data of storage '", k.s, "'");
      int64_t count;
      std::memcpy(&count, count_bytes, 8);
      DG_CHECK(count == it->second.storage_numel, path, ": storage '", k.s, "' records ", count,
               " elements, the pickle says ", it->second.storage_numel);
      legacy_offsets[k.s] = off + 8;
      off += 8 + count * torch_dtype_size(it->second.dtype);
      DG_CHECK(off <= file_size, path, ": truncated inside the data of storage '", k.s, "' (", file_size, " bytes, ",
               off, " needed)");
    }
    for (const auto& [key, t] : storages)
      DG_CHECK(legacy_offsets.count(key), path, ": storage '", key, "' is missing from the legacy key list");
  }
};

TorchFile::TorchFile(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->file.reset(std::fopen(path.c_str(), "rb"));
  DG_CHECK(impl_->file, path, ": cannot open");
  unsigned char magic[4] = {0, 0, 0, 0};
  const size_t got = std::fread(magic, 1, 4, impl_->file.get());
  DG_CHECK(fseeko(impl_->file.get(), 0, SEEK_END) == 0, path, ": cannot seek");
  const int64_t size = ftello(impl_->file.get());
  if (got == 4 && std::memcmp(magic, "PK\x03\x04", 4) == 0) {
    impl_->file.reset();
    impl_->open_zip();
  } else if (got >= 2 && magic[0] == 0x80 && magic[1] == 0x02) {
    impl_->open_legacy(size);
  } else {
    DG_FAIL(path, ": not a PyTorch checkpoint (neither a zip archive nor a legacy pickle stream)");
  }
}

TorchFile::~TorchFile() = default;

const std::string& TorchFile::path() const { return impl_->path; }
const PyValue& TorchFile::root() const { return impl_->root; }
bool TorchFile::is_zip() const { return impl_->zip != nullptr; }

Tensor TorchFile::read(const TorchTensorRef& t, const std::string& name) const {
  Tensor out = Tensor::empty(Shape(t.sizes), name);
  const int64_t n = t.numel();
  if (n == 0) return out;
  const int64_t esize = torch_dtype_size(t.dtype);
  // Contiguous (row-major strides): stream the elements straight into the buffer.
  bool contiguous = true;
  for (int64_t k = static_cast<int64_t>(t.sizes.size()) - 1, expect = 1; k >= 0; --k) {
    if (t.sizes[k] != 1 && t.strides[k] != expect) contiguous = false;
    expect *= t.sizes[k];
  }
  real* dst = out.data();
  if (contiguous) {
    const uint64_t base = static_cast<uint64_t>(t.storage_offset * esize);
    if (t.dtype == TorchDType::Float32 && sizeof(real) == 4) {
      impl_->read_storage(t, base, reinterpret_cast<unsigned char*>(dst), static_cast<uint64_t>(n * 4));
      return out;
    }
    std::vector<unsigned char> chunk;
    const int64_t per = (int64_t(4) << 20) / esize;
    for (int64_t at = 0; at < n; at += per) {
      const int64_t k = std::min(per, n - at);
      chunk.resize(static_cast<size_t>(k * esize));
      impl_->read_storage(t, base + static_cast<uint64_t>(at * esize), chunk.data(), chunk.size());
      for (int64_t j = 0; j < k; ++j) dst[at + j] = element(chunk.data(), t.dtype, j);
    }
    return out;
  }
  // A strided view: read the span it touches, then gather in row-major order.
  int64_t span = 1;
  for (size_t k = 0; k < t.sizes.size(); ++k) span += (t.sizes[k] - 1) * t.strides[k];
  std::vector<unsigned char> buf(static_cast<size_t>(span * esize));
  impl_->read_storage(t, static_cast<uint64_t>(t.storage_offset * esize), buf.data(), buf.size());
  const int nd = static_cast<int>(t.sizes.size());
  std::vector<int64_t> idx(nd, 0);
  for (int64_t i = 0; i < n; ++i) {
    int64_t src = 0;
    for (int k = 0; k < nd; ++k) src += idx[k] * t.strides[k];
    dst[i] = element(buf.data(), t.dtype, src);
    for (int k = nd - 1; k >= 0; --k) {
      if (++idx[k] < t.sizes[k]) break;
      idx[k] = 0;
    }
  }
  return out;
}

std::vector<std::pair<std::string, TorchTensorRef>> torch_tensor_dict(const PyValue& dict, const std::string& what) {
  DG_CHECK(dict.kind == PyValue::Kind::Dict, what, " is ", dict.describe(), ", not a dict of tensors");
  std::vector<std::pair<std::string, TorchTensorRef>> out;
  for (const auto& [k, v] : *dict.entries) {
    DG_CHECK(k.is_string(), what, ": a key is ", k.describe(), ", not a string");
    DG_CHECK(v.kind == PyValue::Kind::Tensor, what, ": '", k.s, "' is ", v.describe(), ", not a tensor");
    out.emplace_back(k.s, *v.tensor);
  }
  return out;
}

DG_NAMESPACE_END

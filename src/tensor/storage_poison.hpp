// Debugging aid for code that reads memory it never wrote: while poisoning is on, every new
// Storage buffer (Tensor::empty and everything built on it) is filled with NaN, so such a read
// gives NaN instead of whatever the allocator returned. The autograd tests run their op table
// with it on, which is how they catch a kernel that accumulates into an uninitialised buffer.
#pragma once

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

void set_storage_poison(bool on);

DG_NAMESPACE_END

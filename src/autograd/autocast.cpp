#include "autograd/autocast.hpp"

DG_NAMESPACE_BEGIN

namespace {
thread_local Precision t_autocast = Precision::Float32;
}

Precision autocast_precision() { return t_autocast; }

AutocastGuard::AutocastGuard(Precision precision) : saved_(t_autocast) { t_autocast = precision; }
AutocastGuard::~AutocastGuard() { t_autocast = saved_; }

DG_NAMESPACE_END

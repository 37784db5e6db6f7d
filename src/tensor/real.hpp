// The scalar type of the model code and the namespace that carries it.
//
// The library is compiled twice from the same sources: `deepgesture` with real = float (what
// users run) and `deepgesture_f64` with real = double (what the central-difference gradient
// checks run, since float32 differences are too coarse to test a backward pass to 1e-6).
// The inline namespaces keep the two builds' symbols apart, so both can live in one binary.
#pragma once

#ifdef DG_REAL_DOUBLE
#define DG_NAMESPACE_BEGIN namespace dg { inline namespace f64 {
#define DG_NAMESPACE_END } }
#else
#define DG_NAMESPACE_BEGIN namespace dg { inline namespace f32 {
#define DG_NAMESPACE_END } }
#endif

DG_NAMESPACE_BEGIN
#ifdef DG_REAL_DOUBLE
using real = double;
#else
using real = float;
#endif
DG_NAMESPACE_END

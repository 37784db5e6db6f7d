/* Every program's OpenMP threads sleep while they wait for work, unless the user chose
 * otherwise: libgomp's default lets idle threads spin (GOMP_SPINCOUNT 300000), which on a
 * machine with any other load takes the cores from the threads that have work (sampling was
 * 2-7x slower beside one busy process; README "Threads").
 *
 * libgomp reads OMP_WAIT_POLICY once, in its constructor, before any constructor of the
 * program. A .preinit_array entry runs earlier still, but setenv() there is lost: libc's own
 * initialisation, which runs after it, resets the environment to the one the kernel passed.
 * So when the variable is unset, the program re-executes itself (/proc/self/exe) once with
 * OMP_WAIT_POLICY=PASSIVE added, before any library has started (about 10 ms of CPU time, measured). If the
 * exec fails (no /proc), the program runs on with libgomp's default.
 *
 * C, and linked into each program directly (CMakeLists.txt): in the dg_app_common library
 * nothing would pull this object in. */
#include <string.h>
#include <unistd.h>

enum { kMaxEnv = 4096 };
static char* dg_env[kMaxEnv + 2];  /* no malloc this early */
static char dg_passive[] = "OMP_WAIT_POLICY=PASSIVE";

static void dg_default_wait_policy(int argc, char** argv, char** envp) {
  (void)argc;
  int n = 0;
  for (; envp[n]; ++n) {
    if (strncmp(envp[n], "OMP_WAIT_POLICY=", 16) == 0) return; /* the user's own setting wins */
    if (n >= kMaxEnv) return;
    dg_env[n] = envp[n];
  }
  dg_env[n] = dg_passive;
  dg_env[n + 1] = 0;
  execve("/proc/self/exe", argv, dg_env);
}

__attribute__((section(".preinit_array"), used)) static void (*const dg_preinit_wait_policy)(int, char**, char**) =
    dg_default_wait_policy;

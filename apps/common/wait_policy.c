/* Every program's OpenMP threads sleep while they wait for work, unless the user chose
 * otherwise: libgomp's default lets idle threads spin for a while, which on a machine with any
 * other load takes the cores from the threads that have work (sampling was 2-7x slower beside
 * one busy process). PASSIVE costs about 10% of batch-1 forward speed on an idle machine.
 *
 * libgomp reads OMP_WAIT_POLICY once, in its own constructor, which runs before any
 * constructor of the program; a .preinit_array entry runs before every shared library's
 * constructors, so it is early enough. The file is C and linked into each program directly
 * (CMakeLists.txt), not through the dg_app_common library, where nothing would pull it in. */
#include <stdlib.h>

static void dg_default_wait_policy(int argc, char** argv, char** envp) {
  (void)argc, (void)argv, (void)envp;
  setenv("OMP_WAIT_POLICY", "PASSIVE", 0); /* 0: a user's own setting wins */
}

__attribute__((section(".preinit_array"), used)) static void (*const dg_preinit_wait_policy)(int, char**, char**) =
    dg_default_wait_policy;

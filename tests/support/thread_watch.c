/* thread_watch.c — LD_PRELOAD shim for `make test` (tools/run_tests.sh, rule T3): records every
 * pthread_create of a test that is not marked as starting threads, in the test binary and in any
 * process it runs (the CLI inherits LD_PRELOAD), then creates the thread as asked.
 *
 * T3: `make tsan` runs only the tests whose source holds the marker TU_STARTS_THREADS
 * (tests/support/testutil.h); the others run under ASan + UBSan and in the gcc and clang builds.
 * So that a test which starts threads cannot be left out of TSan by forgetting the marker, the
 * gcc build runs every unmarked test with this shim and $CVR_TEST_THREAD_LOG naming a file: a
 * line there (program, pid) fails the test with a message naming the marker. Built as a shared
 * library on its own (never linked into a test or the library). */
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef int (*create_fn)(pthread_t *, const pthread_attr_t *, void *(*)(void *), void *);

static void record(void)
{
    const char *path = getenv("CVR_TEST_THREAD_LOG");
    if (!path || !*path) return;
    char prog[512] = "?";
    FILE *c = fopen("/proc/self/cmdline", "rb");
    if (c) {
        size_t n = fread(prog, 1, sizeof prog - 1, c);
        prog[n] = '\0';
        fclose(c);
    }
    FILE *f = fopen(path, "a");
    if (!f) return;
    fprintf(f, "pthread_create in %s (pid %ld)\n", prog, (long)getpid());
    fclose(f);
}

int pthread_create(pthread_t *t, const pthread_attr_t *attr, void *(*fn)(void *), void *arg)
{
    static create_fn real;
    if (!real) {
        void *p = dlsym(RTLD_NEXT, "pthread_create");
        if (!p) return 1; /* EPERM: no real pthread_create to call */
        memcpy(&real, &p, sizeof real); /* ISO C has no object-to-function pointer cast */
    }
    record();
    return real(t, attr, fn, arg);
}

/* ub_probe.c — one bug per case, for tools/sanitizer/probe.sh: which of gcc's and clang's
 * ASan + UBSan (the flags of `make sanitize`) stop at which kind of bug. The kinds are those a
 * renderer and file reader like cvr can make: pointer arithmetic, integer and float conversions,
 * out-of-bounds and freed memory. Run as `ub_probe N`; exit status 0 means the bug went unseen.
 * Not part of the library or the tests; the values come from volatiles so nothing folds away. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static volatile int v_zero = 0, v_forty = 40, v_minus_one = -1;
struct pair { int a[4]; int b; };
static int global4[4];

int main(int argc, char **argv)
{
    int k = argc > 1 ? atoi(argv[1]) : 0;
    switch (k) {
    case 1: { char *p = NULL; char *q = p + v_forty; printf("%p\n", (void *)q); break; }
    case 2: { int *p = NULL; p += v_zero; printf("%p\n", (void *)p); break; }
    case 3: { size_t n = (size_t)v_minus_one; char *p = (char *)&n + n; printf("%p\n", (void *)p); break; }
    case 4: { int x = 0x7fffffff; x += v_forty; printf("%d\n", x); break; }
    case 5: { int x = 1 << v_forty; printf("%d\n", x); break; }
    case 6: { int x = 5 / v_zero; printf("%d\n", x); break; }
    case 7: { double d = 1e30 * v_forty; int x = (int)d; printf("%d\n", x); break; }
    case 8: { float f = 1e30f * (float)v_forty; unsigned short u = (unsigned short)f; printf("%u\n", u); break; }
    case 9: { char buf[16]; memset(buf, 0, sizeof buf); int *p = (int *)(void *)(buf + 1); printf("%d\n", *p); break; }
    case 10: { int *p = malloc(4 * sizeof *p); p[v_forty / 10] = 1; printf("%d\n", p[0]); free(p); break; }
    case 11: { int a[4] = {0}; a[v_forty / 10] = 1; printf("%d\n", a[0]); break; }
    case 12: { global4[v_forty / 10] = 1; printf("%d\n", global4[0]); break; }
    case 13: { struct pair s = {{0}, 0}; int i = v_forty / 10; s.a[i] = 3; printf("%d\n", s.b); break; }
    case 14: { int *p = malloc(8); free(p); printf("%d\n", p[0]); break; }
    case 15: { _Bool b; unsigned char c = 5; memcpy(&b, &c, 1); printf("%d\n", b ? 1 : 0); break; }
    case 16: { int m = v_minus_one; char vla[m]; (void)vla; break; }
    case 17: { void *p = memcpy(NULL, NULL, (size_t)v_zero); printf("%p\n", p); break; }
    default: return 2;
    }
    return 0;
}

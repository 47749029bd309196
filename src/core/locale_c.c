/* locale_c.c — numbers independent of the host's LC_NUMERIC (issue 33): a program that embeds
 * the library may call setlocale(LC_ALL, "") under a decimal-comma locale, and strtod, strtof
 * and printf's %g follow it. C1: the library's number readers and writers (raster scenes,
 * legacy VTK text, ParaView presets written, error messages) run between cvr__c_locale_enter
 * and cvr__c_locale_leave, which switch only the calling thread to a "C" locale object made for
 * that call (newlocale / uselocale, POSIX.1-2008) and back: no global state, and other threads
 * of the host keep their locale. When newlocale fails (out of memory) nothing is switched. */
#include "ctx_internal.h"

void cvr__c_locale_enter(cvr__c_locale *l)
{
    l->c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    l->old = l->c ? uselocale(l->c) : (locale_t)0;
}

void cvr__c_locale_leave(cvr__c_locale *l)
{
    if (!l->c) return;
    uselocale(l->old);
    freelocale(l->c);
    l->c = (locale_t)0;
}

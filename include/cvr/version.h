/** @file cvr/version.h
 * @brief The library's version, at compile time (macros) and at run time (functions).
 * @code{.unparsed}
 * cvr/version.h — the library's version, at compile time (macros) and at run time (functions).
 * Compatibility promise (docs/architecture.md "Versions"): a PATCH release changes no interface; a MINOR release
 * only adds (functions, enum values at the end, options behind existing INIT macros) and keeps
 * every existing call, struct layout and image byte; a MAJOR release may break either and changes
 * the soname (libcvr.so.MAJOR).
 * @endcode */
#ifndef CVR_VERSION_H
#define CVR_VERSION_H

#ifdef __cplusplus
extern "C" {
#endif

/** Major version: a change may break the interface, and changes the soname. */
#define CVR_VERSION_MAJOR 0
/** Minor version: a change only adds. */
#define CVR_VERSION_MINOR 6
/** Patch version: a change only fixes. */
#define CVR_VERSION_PATCH 0
/** The version as "MAJOR.MINOR.PATCH". */
#define CVR_VERSION_STRING "0.6.0"
/** One number, MAJOR * 10000 + MINOR * 100 + PATCH, for `#if` tests. */
#define CVR_VERSION_NUMBER (CVR_VERSION_MAJOR * 10000 + CVR_VERSION_MINOR * 100 + CVR_VERSION_PATCH)

/** The version of the library actually linked: CVR_VERSION_NUMBER of its build. Compare with the
 * macro to detect a header/library mismatch at run time. */
unsigned long cvr_version(void);
/** The same as "MAJOR.MINOR.PATCH" (CVR_VERSION_STRING of the library's build); never NULL. */
const char *cvr_version_string(void);

#ifdef __cplusplus
}
#endif
#endif

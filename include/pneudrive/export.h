/**
 * @file export.h
 * PNEU_API marks the functions of the public API. The library is compiled with hidden
 * visibility, so the shared library exports exactly these (the pneu_ functions of
 * include/pneudrive/); everything else stays internal (tests/exports.sh checks the set).
 */
#ifndef PNEUDRIVE_EXPORT_H
#define PNEUDRIVE_EXPORT_H

#if defined(__GNUC__) || defined(__clang__)
#define PNEU_API __attribute__((visibility("default")))
#else
#define PNEU_API
#endif

#endif

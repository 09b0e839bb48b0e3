/**
 * @file version.h
 * The library's version (the umbrella pneudrive.h includes it).
 */
#ifndef PNEUDRIVE_VERSION_H
#define PNEUDRIVE_VERSION_H

#define PNEUDRIVE_VERSION_MAJOR 0
#define PNEUDRIVE_VERSION_MINOR 1
#define PNEUDRIVE_VERSION_PATCH 0
#define PNEUDRIVE_VERSION_STRING "0.1.0"

#endif

/*
 * FMI 2.0 platform types, written for pneudrive from the Functional Mock-up Interface 2.0
 * specification (section 2.1.2, "Platform Dependent Definitions"), the "default" platform.
 */
#ifndef fmi2TypesPlatform_h
#define fmi2TypesPlatform_h

#define fmi2TypesPlatform "default"

typedef void *fmi2Component;            /* the FMU's instance */
typedef void *fmi2ComponentEnvironment; /* the importer's, passed back to its callbacks */
typedef void *fmi2FMUstate;             /* a saved internal state */
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;

#define fmi2True 1
#define fmi2False 0

#endif

/* A fixture for the layering test: the circuit including an io header must fail it. */
#include "pneudrive/trace.h"
#include "io/jsonpos.h"

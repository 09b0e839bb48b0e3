/* A fixture for layering_detects: the io layer drawing a study with the fitting layer's types. */
#include <math.h>
#include "pneudrive/sweep.h"

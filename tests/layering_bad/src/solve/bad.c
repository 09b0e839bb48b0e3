/* A fixture for the layering test: the solver including the output API must fail it. */
#include <stdio.h>
#include "pneudrive/output.h"

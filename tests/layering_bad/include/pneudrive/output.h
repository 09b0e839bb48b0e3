/* A fixture for layering_detects: the output API carrying the robustness study's types. */
#include "pneudrive/export.h"
#include "pneudrive/robust.h"

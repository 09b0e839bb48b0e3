/**
 * @file pneudrive.h
 * pneudrive: simulation, analysis and tuning of automated pneumatic positioning drives.
 * Umbrella header.
 */
#ifndef PNEUDRIVE_H
#define PNEUDRIVE_H

#include "pneudrive/version.h"
#include "pneudrive/export.h"
#include "pneudrive/status.h"
#include "pneudrive/gas.h"
#include "pneudrive/params.h"
#include "pneudrive/trace.h"
#include "pneudrive/sim.h"
#include "pneudrive/step.h"
#include "pneudrive/plant.h"
#include "pneudrive/netlist.h"
#include "pneudrive/io.h"
#include "pneudrive/report.h"
#include "pneudrive/output.h"
#include "pneudrive/graph.h"
#include "pneudrive/fit.h"
#include "pneudrive/sweep.h"
#include "pneudrive/robust.h"
#include "pneudrive/study_plot.h"
#include "pneudrive/model.h"

#endif

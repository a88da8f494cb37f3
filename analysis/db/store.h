/*
 * store.h - the motor and vehicle database (docs/database.md, the how-to;
 * docs/schema.md, every table and column): what the commands include.
 * It is three layers, each its own header, each above the last:
 *
 *   store_core.h     the file: open, checks, schema and migrations,
 *                    transactions and waiting for another writer
 *   store_records.h  the records: motors and curves, static tests,
 *                    vehicles, flights, balance runs
 *   store_chamber.h  custom motors: a static test's chamber figures,
 *                    the propellants fitted from tests
 *   store_import.h   files in and out: .eng, .rse, thrustcurve-db JSON,
 *                    records INI; db export
 *
 * Only the core's files include SQLite.
 */
#ifndef AN_STORE_H
#define AN_STORE_H

#include "analysis/db/store_chamber.h"
#include "analysis/db/store_core.h"
#include "analysis/db/store_import.h"
#include "analysis/db/store_records.h"

#endif

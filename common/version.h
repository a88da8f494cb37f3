/* version.h - the suite's version, recorded in run files and databases. */
#ifndef AD_VERSION_H
#define AD_VERSION_H

#define AD_VERSION "0.1.0"

#endif

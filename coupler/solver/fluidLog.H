/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)

Class
    Foam::fluidLog

Description
    Per-step logs in <case>/postProcessing/ (whitespace columns, '#' header),
    written by the master rank:
      pressureDrop.dat     time p_in p_out dp           [s Pa Pa Pa]
        area-mean physical pressure on the inlet and outlet patches
      continuityErrors.dat time sumLocal global meanAbsDeps
        dt*V-weighted mean of |d(eps)/dt + div(eps u)|, of the signed value,
        and V-weighted mean of |eps - eps_old| (to make the first relative)

    A run that starts at t0 > 0 (a restart) continues the logs: the lines of
    the earlier run up to t0 are kept (the pressure line at t0 itself is
    written again by the restart's handshake), later ones are dropped, and
    new lines are appended, so the history covers the whole run.  The kept
    part is rewritten through a temporary file and a rename, so a crash
    never leaves a half-rewritten log.

\*---------------------------------------------------------------------------*/

#ifndef fluidLog_H
#define fluidLog_H

#include "volFields.H"
#include "surfaceFields.H"
#include <fstream>
#include <memory>
#include <string>

namespace Foam
{

class fluidLog
{
    std::unique_ptr<std::ofstream> dpFile_;
    std::unique_ptr<std::ofstream> contFile_;

    //- Open 'path' for appending after keeping the lines of an earlier run
    //  with time < tKeep (a fresh file with 'header' when tKeep <= 0)
    static std::unique_ptr<std::ofstream> open
    (
        const std::string& path,
        const char* header,
        scalar tKeep
    );

public:

    explicit fluidLog(const Time& runTime);

    //- Area-mean of a patch field [same unit as the field]
    static scalar patchMean(const volScalarField& p, label patchi);

    void writePressureDrop(scalar t, scalar pIn, scalar pOut);

    void writeContinuity
    (
        scalar t,
        scalar sumLocal,
        scalar global,
        scalar meanAbsDeps
    );
};

} // End namespace Foam

#endif

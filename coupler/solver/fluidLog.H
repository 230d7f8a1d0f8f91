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

\*---------------------------------------------------------------------------*/

#ifndef fluidLog_H
#define fluidLog_H

#include "volFields.H"
#include "surfaceFields.H"
#include "OFstream.H"
#include "autoPtr.H"

namespace Foam
{

class fluidLog
{
    autoPtr<OFstream> dpFile_;
    autoPtr<OFstream> contFile_;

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

/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)
\*---------------------------------------------------------------------------*/

#include "fluidLog.H"
#include "OSspecific.H"
#include "IOmanip.H"

Foam::fluidLog::fluidLog(const Time& runTime)
{
    if (Pstream::master())
    {
        const fileName dir(runTime.globalPath()/"postProcessing");
        mkDir(dir);
        dpFile_.reset(new OFstream(dir/"pressureDrop.dat"));
        dpFile_() << "# time[s] p_in[Pa] p_out[Pa] dp[Pa]" << nl;
        contFile_.reset(new OFstream(dir/"continuityErrors.dat"));
        contFile_() << "# time[s] sumLocal global meanAbsDeps" << nl;
    }
}


Foam::scalar Foam::fluidLog::patchMean(const volScalarField& p, label patchi)
{
    const scalarField& magSf = p.mesh().magSf().boundaryField()[patchi];
    const scalar area = gSum(magSf);
    return area > 0 ? gSum(magSf*p.boundaryField()[patchi])/area : 0;
}


void Foam::fluidLog::writePressureDrop(scalar t, scalar pIn, scalar pOut)
{
    if (dpFile_.valid())
    {
        dpFile_() << setprecision(17) << t << ' ' << pIn << ' ' << pOut
            << ' ' << pIn - pOut << endl;
    }
}


void Foam::fluidLog::writeContinuity
(
    scalar t,
    scalar sumLocal,
    scalar global,
    scalar meanAbsDeps
)
{
    if (contFile_.valid())
    {
        contFile_() << setprecision(17) << t << ' ' << sumLocal << ' '
            << global << ' ' << meanAbsDeps << endl;
    }
}

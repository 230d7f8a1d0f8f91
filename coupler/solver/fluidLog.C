/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)
\*---------------------------------------------------------------------------*/

#include "fluidLog.H"
#include "OSspecific.H"
#include <cstdio>
#include <iomanip>
#include <sstream>

std::unique_ptr<std::ofstream> Foam::fluidLog::open
(
    const std::string& path,
    const char* header,
    scalar tKeep
)
{
    std::string kept = std::string(header) + "\n";
    if (tKeep > 0)
    {
        std::ifstream in(path);
        std::string line;
        while (std::getline(in, line))
        {
            if (line.empty() || line[0] == '#')
            {
                continue;
            }
            std::istringstream is(line);
            double t;
            if ((is >> t) && t < tKeep)
            {
                kept += line + "\n";
            }
        }
    }
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << kept;
        if (!out.good())
        {
            FatalErrorInFunction
                << "cannot write " << tmp << exit(FatalError);
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
    {
        FatalErrorInFunction
            << "cannot rename " << tmp << " to " << path << exit(FatalError);
    }
    std::unique_ptr<std::ofstream> os(new std::ofstream(path, std::ios::app));
    *os << std::setprecision(17);
    return os;
}


Foam::fluidLog::fluidLog(const Time& runTime)
{
    if (Pstream::master())
    {
        const fileName dir(runTime.globalPath()/"postProcessing");
        mkDir(dir);
        // Times are on the step grid: half a step separates "up to t0" from
        // "after t0" without rounding doubts
        const scalar t0 = runTime.startTime().value();
        const scalar half = 0.5*runTime.deltaTValue();
        dpFile_ = open
        (
            dir/"pressureDrop.dat",
            "# time[s] p_in[Pa] p_out[Pa] dp[Pa]",
            t0 > 0 ? t0 - half : 0
        );
        contFile_ = open
        (
            dir/"continuityErrors.dat",
            "# time[s] sumLocal global meanAbsDeps",
            t0 > 0 ? t0 + half : 0
        );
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
    if (dpFile_)
    {
        *dpFile_ << t << ' ' << pIn << ' ' << pOut << ' ' << pIn - pOut
            << std::endl;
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
    if (contFile_)
    {
        *contFile_ << t << ' ' << sumLocal << ' ' << global << ' '
            << meanAbsDeps << std::endl;
    }
}

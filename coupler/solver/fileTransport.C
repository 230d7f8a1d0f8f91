/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)
\*---------------------------------------------------------------------------*/

#include "fileTransport.H"
#include "OSspecific.H"
#include "bridgeStartup.H"
#include <cstdio>
#include <chrono>
#include <thread>
#include <vector>
#include <sys/stat.h>

Foam::fileTransport::fileTransport
(
    const fvMesh& mesh,
    const couplingControl& control
)
:
    bridgeTransport(mesh, control),
    dir_(mesh.time().globalPath()/control.bridgeDir())
{
    if (Pstream::master())
    {
        mkDir(dir_);
    }
    Pstream::scatter(dir_);  // acts as a barrier: the folder exists now
    const List<int64_t> h = helloInts();
    const List<double> r = helloReals();
    writeAtomic
    (
        "hello." + Foam::name(Pstream::myProcNo()),
        {
            {h.cdata(), h.size()*sizeof(int64_t)},
            {r.cdata(), r.size()*sizeof(double)}
        }
    );
}


void Foam::fileTransport::writeAtomic
(
    const word& name,
    const std::vector<std::pair<const void*, size_t>>& parts
) const
{
    const std::string final = dir_/name;
    const std::string tmp = final + ".tmp";
    FILE* fp = std::fopen(tmp.c_str(), "wb");
    bool ok = (fp != nullptr);
    for (const auto& part : parts)
    {
        ok = ok && std::fwrite(part.first, 1, part.second, fp) == part.second;
    }
    ok = (fp != nullptr) && (std::fclose(fp) == 0) && ok;
    if (!ok || std::rename(tmp.c_str(), final.c_str()) != 0)
    {
        FatalErrorInFunction
            << "file bridge: cannot write " << final << exit(FatalError);
    }
}


void Foam::fileTransport::receive(label step, particleMessage& msg)
{
    const std::string path = dir_/("in." + Foam::name(step));
    const auto t0 = std::chrono::steady_clock::now();
    std::chrono::microseconds nap(50);
    struct stat st;
    while (::stat(path.c_str(), &st) != 0)
    {
        const double waited = std::chrono::duration<double>
        (
            std::chrono::steady_clock::now() - t0
        ).count();
        if (waited > control_.timeout())
        {
            FatalErrorInFunction
                << "file bridge: no message for step " << step << " ("
                << path << ") within bridgeTimeout = " << control_.timeout()
                << " s: the particle side has stopped or died"
                << exit(FatalError);
        }
        checkPartner("file bridge: waiting for the particle message", step);
        std::this_thread::sleep_for(nap);
        nap = std::min(2*nap, std::chrono::microseconds(2000));
    }

    // header: magic, runId, step, nCells, stop flag
    FILE* fp = std::fopen(path.c_str(), "rb");
    int64_t head[5] = {0, 0, 0, 0, 0};
    const bool headOk = fp && std::fread(head, sizeof(int64_t), 5, fp) == 5;
    if (!headOk || head[0] != magic || head[2] != step)
    {
        if (fp) std::fclose(fp);
        FatalErrorInFunction
            << "file bridge: " << path << " is not a particle message for "
            << "step " << step << " (header magic/step " << head[0] << "/"
            << head[2] << ")" << exit(FatalError);
    }
    if (head[1] != bridgeStartup::runId())
    {
        std::fclose(fp);
        checkRunId(head[1], ("file bridge: " + path).c_str(), step);
    }
    msg.step = step;
    msg.stop = (head[4] != 0);
    if (msg.stop)
    {
        std::fclose(fp);
        return;
    }
    if (head[3] != nGlobal_)
    {
        std::fclose(fp);
        FatalErrorInFunction
            << "file bridge: " << path << " holds " << head[3]
            << " cells, the mesh has " << nGlobal_ << exit(FatalError);
    }
    std::vector<double> body(8*nGlobal_);
    const size_t got = std::fread(body.data(), sizeof(double), body.size(), fp);
    std::fclose(fp);
    if (got != body.size())
    {
        static const char* names[] = {"eps", "Ksl", "Us", "Us", "Us", "f", "f", "f"};
        FatalErrorInFunction
            << "file bridge: " << path << " is short: " << got << " of "
            << body.size() << " values; field '"
            << names[std::min<size_t>(7, got/std::max<label>(nGlobal_, 1))]
            << "' is missing or incomplete" << exit(FatalError);
    }
    unpackParticle(body.data(), nGlobal_, globalCells_, msg);
}


void Foam::fileTransport::send(const fluidMessage& msg)
{
    const List<double> body = packFluid(msg);
    const int64_t head[5] =
    {
        magic, bridgeStartup::runId(), msg.step,
        int64_t(globalCells_.size()), Pstream::nProcs()
    };
    const double scal[4] = {msg.time, msg.pIn, msg.pOut, msg.dp};
    writeAtomic
    (
        "out." + Foam::name(msg.step) + "." + Foam::name(Pstream::myProcNo()),
        {
            {head, sizeof(head)},
            {scal, sizeof(scal)},
            {body.cdata(), body.size()*sizeof(double)}
        }
    );
}

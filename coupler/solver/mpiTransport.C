/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)
\*---------------------------------------------------------------------------*/

#include "mpiTransport.H"
#include "bridgeStartup.H"
#include <cstring>
#include <chrono>
#include <thread>

Foam::mpiTransport::mpiTransport
(
    const fvMesh& mesh,
    const couplingControl& control
)
:
    bridgeTransport(mesh, control),
    parent_(MPI_COMM_NULL),
    ownMpi_(bridgeStartup::ownsMpi()),
    connected_(false)
{
    // Normally initialised by bridgeStartup already (serial '-bridge mpi')
    // or by Pstream (-parallel); here only when 'bridge mpi' came from
    // couplingProperties alone
    int flag = 0;
    MPI_Initialized(&flag);
    if (!flag)
    {
        MPI_Init(nullptr, nullptr);
        ownMpi_ = true;
    }
    MPI_Comm_get_parent(&parent_);
    if (parent_ == MPI_COMM_NULL)
    {
        FatalErrorInFunction
            << "bridge mpi: this process has no MPI parent; the mpi bridge "
            << "needs the solver started by MPI_Comm_spawn (Python MPIBridge)"
            << exit(FatalError);
    }
    connected_ = true;
    List<int64_t> h = helloInts();
    List<double> r = helloReals();
    MPI_Request req[2];
    MPI_Isend(h.data(), h.size(), MPI_INT64_T, 0, 101, parent_, &req[0]);
    MPI_Isend(r.data(), r.size(), MPI_DOUBLE, 0, 102, parent_, &req[1]);
    wait(req[0], "hello", 0);
    wait(req[1], "hello", 0);
}


Foam::mpiTransport::~mpiTransport()
{
    finish();
    if (ownMpi_)
    {
        int fin = 0;
        MPI_Finalized(&fin);
        if (!fin)
        {
            MPI_Finalize();
        }
    }
}


void Foam::mpiTransport::finish()
{
    if (connected_)
    {
        connected_ = false;
        MPI_Comm_disconnect(&parent_);
    }
}


void Foam::mpiTransport::wait
(
    MPI_Request& req,
    const char* what,
    label step
) const
{
    const auto t0 = std::chrono::steady_clock::now();
    std::chrono::microseconds nap(20);
    int done = 0;
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    while (!done)
    {
        const double waited = std::chrono::duration<double>
        (
            std::chrono::steady_clock::now() - t0
        ).count();
        if (waited > control_.timeout())
        {
            FatalErrorInFunction
                << "mpi bridge: " << what << " for step " << step
                << " not done within bridgeTimeout = " << control_.timeout()
                << " s: the particle side has stopped or died"
                << exit(FatalError);
        }
        checkPartner((std::string("mpi bridge: ") + what).c_str(), step);
        std::this_thread::sleep_for(nap);
        nap = std::min(2*nap, std::chrono::microseconds(1000));
        MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    }
}


void Foam::mpiTransport::receive(label step, particleMessage& msg)
{
    const label lead = 3;
    const label n = globalCells_.size();
    List<double> buf(lead + 8*n);
    MPI_Request req;
    MPI_Irecv(buf.data(), buf.size(), MPI_DOUBLE, 0, 103, parent_, &req);
    wait(req, "particle message", step);
    int64_t id = 0;
    std::memcpy(&id, &buf[2], sizeof(id));   // the run id travels as its bits
    checkRunId(id, "mpi bridge: particle message", step);
    if (label(buf[0]) != step)
    {
        FatalErrorInFunction
            << "mpi bridge: got step " << label(buf[0]) << ", expected "
            << step << exit(FatalError);
    }
    msg.step = step;
    msg.stop = (buf[1] != 0);
    if (!msg.stop)
    {
        unpackParticle(buf.cdata() + lead, n, identity(n), msg);
    }
}


void Foam::mpiTransport::send(const fluidMessage& msg)
{
    const List<double> body = packFluid(msg);
    const label lead = 6;
    List<double> buf(lead + body.size());
    buf[0] = msg.step;
    buf[1] = msg.time;
    buf[2] = msg.pIn;
    buf[3] = msg.pOut;
    buf[4] = msg.dp;
    const int64_t id = bridgeStartup::runId();
    std::memcpy(&buf[5], &id, sizeof(id));
    forAll(body, i)
    {
        buf[lead + i] = body[i];
    }
    MPI_Request req;
    MPI_Isend(buf.data(), buf.size(), MPI_DOUBLE, 0, 104, parent_, &req);
    wait(req, "fluid message", msg.step);
}

/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)
\*---------------------------------------------------------------------------*/

#include "bridgeStartup.H"
#include <mpi.h>
#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

namespace
{
    int64_t runId_ = 0;
    long partnerPid_ = 0;
    bool ownsMpi_ = false;
    bool gone_ = false;
    std::chrono::steady_clock::time_point lastCheck_;

    bool processGone(long pid)
    {
        if (::kill(pid, 0) != 0 && errno == ESRCH)
        {
            return true;
        }
        // A zombie has exited too (its parent has not reaped it yet)
        const std::string stat = "/proc/" + std::to_string(pid) + "/stat";
        FILE* fp = std::fopen(stat.c_str(), "r");
        if (!fp)
        {
            return true;
        }
        char buf[512];
        const size_t n = std::fread(buf, 1, sizeof(buf) - 1, fp);
        std::fclose(fp);
        buf[n] = '\0';
        const char* close = std::strrchr(buf, ')');
        return close && close[1] == ' ' && close[2] == 'Z';
    }

    long long parseInteger(const char* opt, const char* text)
    {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(text, &end, 10);
        if (errno != 0 || end == text || *end != '\0')
        {
            std::fprintf
            (
                stderr,
                "\n--> FOAM FATAL ERROR: \noption -%s '%s' is not an integer\n"
                "\nFOAM exiting\n\n",
                opt, text
            );
            std::exit(1);
        }
        return v;
    }
}


void Foam::bridgeStartup::init(int argc, char* argv[])
{
    bool mpiBridge = false;
    bool parallel = false;
    for (int i = 1; i < argc; ++i)
    {
        const std::string a(argv[i]);
        const bool hasValue = (i + 1 < argc);
        if (a == "-parallel")
        {
            parallel = true;
        }
        else if (a == "-bridge" && hasValue)
        {
            mpiBridge = (std::string(argv[i + 1]) == "mpi");
        }
        else if (a == "-runId" && hasValue)
        {
            runId_ = parseInteger("runId", argv[i + 1]);
        }
        else if (a == "-partnerPid" && hasValue)
        {
            partnerPid_ = parseInteger("partnerPid", argv[i + 1]);
        }
    }

    if (partnerPid_ > 0)
    {
        // A solver started for a partner never outlives its parent (Python,
        // mpirun or orted); the pid checks in the bridge waits cover a
        // partner that is not the parent.
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (processGone(partnerPid_))
        {
            std::fprintf
            (
                stderr,
                "\n--> FOAM FATAL ERROR: \nthe particle side (pid %ld) exited "
                "before the solver started\n\nFOAM exiting\n\n",
                partnerPid_
            );
            std::exit(1);
        }
    }

    if (mpiBridge && !parallel)
    {
        int flag = 0;
        MPI_Initialized(&flag);
        if (!flag)
        {
            MPI_Init(nullptr, nullptr);
            ownsMpi_ = true;
        }
    }
    lastCheck_ = std::chrono::steady_clock::now();
}


int64_t Foam::bridgeStartup::runId()
{
    return runId_;
}


long Foam::bridgeStartup::partnerPid()
{
    return partnerPid_;
}


bool Foam::bridgeStartup::ownsMpi()
{
    return ownsMpi_;
}


bool Foam::bridgeStartup::partnerGone()
{
    if (partnerPid_ <= 0 || gone_)
    {
        return gone_;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - lastCheck_ < std::chrono::milliseconds(100))
    {
        return false;
    }
    lastCheck_ = now;
    gone_ = processGone(partnerPid_);
    return gone_;
}

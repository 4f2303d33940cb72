#ifndef FLEETMAP_TRANSPORT_SHUTDOWN_H_
#define FLEETMAP_TRANSPORT_SHUTDOWN_H_

namespace fleetmap {

// Installs SIGINT and SIGTERM handlers that only set a flag; long-running
// loops poll StopRequested() (every wait of the services is bounded, 100 ms).
void InstallStopHandlers();
bool StopRequested();
// The signal that asked to stop, or 0.
int StopSignal();

}  // namespace fleetmap

#endif  // FLEETMAP_TRANSPORT_SHUTDOWN_H_

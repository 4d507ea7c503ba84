# State of the bridge's IMC link to one vehicle (latched: published on change and
# every second). header.stamp = bridge time.
std_msgs/Header header

string vehicle            # ROS name of the vehicle (the bridge's namespace)
string url                # IMC link URL, e.g. tcp://127.0.0.1:6006
bool connected            # transport connected (TCP) / peer heard (UDP)
bool up                   # data received recently (within the link timeout)
string vehicle_name       # IMC system name learnt from the vehicle ("" = unknown)
uint16 vehicle_imc_id     # IMC address of the vehicle (65535 = unknown)
uint16 bridge_imc_id      # the bridge's own IMC address
float64 last_rx_age       # s, since the last packet from the vehicle (negative = never)
uint64 rx_packets         # packets received
uint64 tx_packets         # packets sent
uint64 crc_errors         # frames dropped for a bad CRC
uint64 resync_bytes       # bytes skipped to resynchronise the stream
uint64 reconnects         # transport reconnections
uint64 retries            # PlanControl request retransmissions

# One IMC frame as received, for full-fidelity recording (topic imc/raw, off by
# default). header.stamp = IMC header timestamp.
std_msgs/Header header

uint16 mgid        # IMC message id
float64 timestamp  # s, IMC header timestamp (Unix epoch, full fp64 precision)
uint16 src         # source IMC address
uint8 src_ent      # source entity
uint16 dst         # destination IMC address
uint8 dst_ent      # destination entity
uint8[] payload    # payload bytes, little-endian (re-encoded if the sender was big-endian)

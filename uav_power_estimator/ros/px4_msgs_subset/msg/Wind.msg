uint64 timestamp		# time since system start (microseconds)
uint64 timestamp_sample		# time of the data the estimate rests on (microseconds)

float32 windspeed_north		# wind velocity, north component (m/s)
float32 windspeed_east		# wind velocity, east component (m/s)

float32 variance_north		# variance of windspeed_north ((m/s)^2; 0 when not estimated)
float32 variance_east		# variance of windspeed_east ((m/s)^2; 0 when not estimated)

float32 tas_innov		# true airspeed innovation
float32 tas_innov_var		# its variance

float32 beta_innov		# sideslip innovation
float32 beta_innov_var		# its variance

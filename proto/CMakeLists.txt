# proto/: slabfarm/v1 messages and the wire codec — arrive with the farm issue.

bool isEnabled
int32 complete
string controlUid
bool timedOut
string[] errorCodes
string[] labels
int32 NOT_COMPLETE = 0
int32 COMPLETE_W_FAILURE = 1
int32 COMPLETE_W_SUCCESS = 2

# The retarget module arrives with the retarget/export issue.

<?xml version="1.0"?>
<!DOCTYPE LIGO_LW SYSTEM "http://ldas-sw.ligo.caltech.edu/doc/ligolwAPI/html/ligolw_dtd.txt">
<LIGO_LW Name="Diagnostics_Results" Type="Diag">
  <LIGO_LW Name="Result[0]" Type="TransferFunction">
    <Time Name="t0" Type="GPS">1400000000.000000000</Time>
    <Param Name="Subtype" Type="int">3</Param>
    <Param Name="Averages" Type="int">10</Param>
    <Param Name="Window" Type="int">1</Param>
    <Param Name="AverageType" Type="int">0</Param>
    <Param Name="BW" Type="double">0.1</Param>
    <Param Name="f0" Type="double">0</Param>
    <Param Name="df" Type="double">0</Param>
    <Param Name="N" Type="int">60</Param>
    <Param Name="M" Type="int">2</Param>
    <Param Name="ChannelA" Type="string">X1:SUS-QUAD_M0_TEST_P_EXC</Param>
    <Param Name="ChannelB[0]" Type="string">X1:SUS-QUAD_M0_DAMP_P_IN1</Param>
    <Param Name="ChannelB[1]" Type="string">X1:SUS-QUAD_M0_DAMP_L_IN1</Param>
    <Array Name="Result[0]" Type="floatComplex">
      <Dim>60</Dim>
      <Dim>3</Dim>
      <Stream Type="Local" Encoding="LittleEndian,base64">zcxMPgAAAAB5A1o+AAAAAGQUaD4AAAAApA13PgAAAAAbf4M+AAAAAAf7iz4AAAAAFAOVPgAAAABNoJ4+AAAAAFPcqD4AAAAAY8GzPgAAAABmWr8+AAAAAPiyyz4AAAAAddfYPgAAAAAF1eY+AAAAAKq59T4AAAAAJsoCPwAAAABlOgs/AAAAAAU2FD8AAAAAA8YdPwAAAADz8yc/AAAAAAXKMj8AAAAAE1M+PwAAAACnmko/AAAAAA6tVz8AAAAAXpdlPwAAAACEZ3Q/AAAAACoWgj8AAAAAzXqKPwAAAAAQapM/AAAAAObsnD8AAAAA0wynPwAAAAD807E/AAAAAClNvT8AAAAA2IPJPwAAAABChNY/AAAAAGxb5D8AAAAALxfzPwAAAAAmYwFAAAAAADy8CUAAAAAAM58SQAAAAADzFBxAAAAAAPImJkAAAAAARd8wQAAAAACpSDxAAAAAAIluSEAAAAAAD11VQAAAAAAsIWNAAAAAAKnIcUAAAAAAGbGAQAAAAACx/ohAAAAAAG7VkUAAAAAAKT6bQAAAAABMQqVAAAAAAN/rr0AAAAAAj0W7QAAAAAC3WsdAAAAAAHE31EAAAAAAnejhQAAAAADve/BAAAAAAAAAAEEAAAAAxMcJxd/0W0ThOAfFh91xRJyEA8V7z4REa4H8xIojkUQm++3EaeWcRGLp2sT6SaZENMHDxAbMqkTlu6rE8eunRD/Qk8RMuJxERCGDxGkIi0Qfm3XE2LltRLBidMRiekhEgQF+xFE4K0RCwobE4GMXRF2kj8TvTQxEbpaYxHClCERsBaHEkDELRDqmqMTdBRNEIFCvxNqQH0R24LTETZcwRGwkucR8J0ZEkMO7xO+HYESkJbzEzg2ARFxOucRtk5JEZq+xxLmdp0TXOKPEbuS9RNlyjMT64NJEvHZWxD2y4kRs0QHEw4bjRPdhYsOoq8tEGQxUw4mlqUSksbDDF4iyRPoX/MJw/sxEBwtwQ9x/w0R9UexDgKekRMf1DESSVYNEXWQNRN+fTUSxyQFEQyYhRFms4EOqeQBEtvG4QxSW1EPjtpBDZzC8Q3+PW0N8a7lDdvI8Q0KwzEOCym9DQkHgQ788pUMpgMhD+6C0Q4bjk0ODValD+89OQ4rWlUOXCRNDyT+CQ4du10K5hWFDRAmiQshTQ0PLxnhCcnopQ7bvQUJkWhNDr/QYQvddAEM0b/NBYgvgQikSw0El0MNCPi6dQZRcq0LzbH5BbSGWQlmpTkHOp4NCFF0oQdMYZ0J2gAlBrpoawFrE6j/I7BbAqssEQABcEMDqlRZAY3IFwHiTKkCboOi/t98/QHb9tb8gWVRAN0hhvwM+ZEAIpFS+KJlqQB9eCD9HBGNAVPWfP66fS0B61+0/0IskQL5aEEACQdo/KjwNQO4GJD+JDMU/AwE6vvFSOj8sBbq+NmNSPpdeTb4lZa29etvbO8A8ir4jK0Y+GJXUvrdiwD5rhQu/U24VP7jhKb9CxFo/g2VBv3bpnj8k8EK/QHjqP9+E+b6S4DBAUrI0P1ntgkBe+INA4OuLQCA70ECXENw8AZZ+QCFTTcDy47M/PU5gwBQXWL6VJi/APy5fv7Cbyb9/kyq/nwhLv1ch+74e4CS/igIUvw5nA78/1yi/er17vjP0Gb/Mutw9l2mAvhu11z4TFHw+SEJ3PiGFfj57VRK+3LubPX2qjL7GYn29WzKTvs7AM76HlIS+ViaTvmE/P74QwL2+NbYMva9qrb7IdTw+WLC2veOOrz5D1tc9OsghPmKrjz0QUUs9FggjPaZpqjwBocU8ebcxPNwDfzxk1tA73QssPAT6gjuRhe87pbQqOzGDqjs1/+M6YNR2OxjYmjq36zQ7wu1UOp/sBTukyBM6QtbHOuWqzjnmDJY6UmCROXiGYjooiU05</Stream>
    </Array>
  </LIGO_LW>
  <LIGO_LW Name="Result[1]" Type="TransferFunction">
    <Time Name="t0" Type="GPS">1400000000.000000000</Time>
    <Param Name="Subtype" Type="int">5</Param>
    <Param Name="Averages" Type="int">10</Param>
    <Param Name="Window" Type="int">1</Param>
    <Param Name="AverageType" Type="int">0</Param>
    <Param Name="BW" Type="double">0.1</Param>
    <Param Name="f0" Type="double">0</Param>
    <Param Name="df" Type="double">0</Param>
    <Param Name="N" Type="int">60</Param>
    <Param Name="M" Type="int">2</Param>
    <Param Name="ChannelA" Type="string">X1:SUS-QUAD_M0_TEST_P_EXC</Param>
    <Param Name="ChannelB[0]" Type="string">X1:SUS-QUAD_M0_DAMP_P_IN1</Param>
    <Param Name="ChannelB[1]" Type="string">X1:SUS-QUAD_M0_DAMP_L_IN1</Param>
    <Array Name="Result[1]" Type="float">
      <Dim>60</Dim>
      <Dim>3</Dim>
      <Stream Type="Local" Encoding="LittleEndian,base64">zcxMPnkDWj5kFGg+pA13Pht/gz4H+4s+FAOVPk2gnj5T3Kg+Y8GzPmZavz74sss+ddfYPgXV5j6qufU+JsoCP2U6Cz8FNhQ/A8YdP/PzJz8FyjI/E1M+P6eaSj8OrVc/XpdlP4RndD8qFoI/zXqKPxBqkz/m7Jw/0wynP/zTsT8pTb0/2IPJP0KE1j9sW+Q/LxfzPyZjAUA8vAlAM58SQPMUHEDyJiZARd8wQKlIPECJbkhAD11VQCwhY0CpyHFAGbGAQLH+iEBu1ZFAKT6bQExCpUDf669Aj0W7QLdax0BxN9RAnejhQO978EAAAABBy353P2yDdj8LnnU/UtV0PxQvdD8msHM/NlxzP7U1cz/BPXM/HnRzPznXcz8vZHQ/6xZ1PzrqdT/613Y/RNl3P5/meD85+Hk/IAZ7P30IfD/R93w/KM19P1CCfj8GEn8/H3h/P6Oxfz/nvH8/lpl/P7lIfz+mzH4/+ih+P3RifT/Zfnw/xIR7P3h7ej+qank/RFp4PzJSdz8cWnY/OHl1Pw22dD9FFnQ/hp5zP0hScz/DM3M/2kNzPxSCcz+j7HM/cIB0Py85dT+EEXY/JQN3Pw8HeD+2FXk/Pid6P7Uzez9QM3w/ox59P9nufT/lnX4/y353P2yDdj8LnnU/UtV0PxQvdD8msHM/NlxzP7U1cz/BPXM/HnRzPznXcz8vZHQ/6xZ1PzrqdT/613Y/RNl3P5/meD85+Hk/IAZ7P30IfD/R93w/KM19P1CCfj8GEn8/H3h/P6Oxfz/nvH8/lpl/P7lIfz+mzH4/+ih+P3RifT/Zfnw/xIR7P3h7ej+qank/RFp4PzJSdz8cWnY/OHl1Pw22dD9FFnQ/hp5zP0hScz/DM3M/2kNzPxSCcz+j7HM/cIB0Py85dT+EEXY/JQN3Pw8HeD+2FXk/Pid6P7Uzez9QM3w/ox59P9nufT/lnX4/</Stream>
    </Array>
  </LIGO_LW>
</LIGO_LW>

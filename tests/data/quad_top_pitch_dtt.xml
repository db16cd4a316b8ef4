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
      <Stream Type="Local" Encoding="LittleEndian,base64">zcxMPgAAAAB5A1o+AAAAAGQUaD4AAAAApA13PgAAAAAbf4M+AAAAAAf7iz4AAAAAFAOVPgAAAABNoJ4+AAAAAFPcqD4AAAAAY8GzPgAAAABmWr8+AAAAAPiyyz4AAAAAddfYPgAAAAAF1eY+AAAAAKq59T4AAAAAJsoCPwAAAABlOgs/AAAAAAU2FD8AAAAAA8YdPwAAAADz8yc/AAAAAAXKMj8AAAAAE1M+PwAAAACnmko/AAAAAA6tVz8AAAAAXpdlPwAAAACEZ3Q/AAAAACoWgj8AAAAAzXqKPwAAAAAQapM/AAAAAObsnD8AAAAA0wynPwAAAAD807E/AAAAAClNvT8AAAAA2IPJPwAAAABChNY/AAAAAGxb5D8AAAAALxfzPwAAAAAmYwFAAAAAADy8CUAAAAAAM58SQAAAAADzFBxAAAAAAPImJkAAAAAARd8wQAAAAACpSDxAAAAAAIluSEAAAAAAD11VQAAAAAAsIWNAAAAAAKnIcUAAAAAAGbGAQAAAAACx/ohAAAAAAG7VkUAAAAAAKT6bQAAAAABMQqVAAAAAAN/rr0AAAAAAj0W7QAAAAAC3WsdAAAAAAHE31EAAAAAAnejhQAAAAADve/BAAAAAAAAAAEEAAAAAxMcJxdz0W0ThOAfFg91xRJyEA8V5z4REbIH8xIcjkUQn++3EZuWcRGXp2sT3SaZEN8HDxATMqkTqu6rE8OunREPQk8RNuJxESCGDxGwIi0Qim3XE4LltRLBidMRqekhEfgF+xFY4K0RBwobE4mMXRFykj8TwTQxEbZaYxHClCERrBaHEkDELRDmmqMTcBRNEHlCvxNiQH0R14LTES5cwRGskucR4J0ZEj8O7xOqHYESlJbzEyg2ARF9OucRok5JEcK+xxLadp0TiOKPEf+S9RMRyjMQB4dJEsXZWxC6y4kR70QHEuobjRDViYsOoq8tELAxUw4ulqUStsbDDFoiyRE8Y/MJw/sxE3QpwQ99/w0RwUexDhaekRMT1DESWVYNEXGQNROefTUSzyQFESyYhRGCs4EOveQBEv/G4QxyW1EPstpBDazC8Q5GPW0N7a7lDgPI8QzywzEN8ym9DPUHgQ7o8pUMqgMhD+aC0Q4rjk0OEValDAtBOQ4zWlUOcCRNDyz+CQ41u10K8hWFDSAmiQspTQ0PSxnhCdHopQ7zvQUJmWhNDs/QYQvhdAEM7b/NBZQvgQi4Sw0Eo0MNCQi6dQZZcq0L6bH5BbyGWQl+pTkHPp4NCGV0oQdYYZ0J6gAlBNZoawGfD6j9F7BbADcsEQHdbEMAflRZA3HEFwHGSKkC0n+i/Zd4/QO38tb93V1RAiUhhv/87ZEBdrlS+2ZZqQFBYCD/eAWNAaPCfP4ydS0B50O0/nYokQMlWEEBSQto/lDkNQM0RJD9SDMU/tdc5vptVOj9q/Lm+TmpSPqdZTb4bXa29+eHbOyU7ir5pKEY+IpPUvqFfwD4EhAu/b2sVP8vfKb8Nv1o/Z2NBv73knj/b70K/hm/qPwyZ+b6W2DBA9300P7TngkBX6INAqvCLQGE90ED3je08yKd+QIdMTcC+9LM/pVBgwNPjV77MKC/A9Sdfv5Wdyb+njiq/6QlLv9MX+7753yS/K/wTvwFnA79Ozyi/ist7virwGb/4X9w9/IeAvmyh1z4w7Hs+EY93PnKxfj7cJhK+jxKcPfKmjL5v3Hy9BjWTvnejM77OmYS+5BeTvqhQP745sr2+VjINvWtlrb46PDw+hy63veJ7rz4ztdc9R94hPrSpjz2eY0s93gIjPV1pqjw0k8U8s6kxPOPnfjzQudA7DPIrPIDhgjupV+87rYwqOwdbqjsUv+M6lY52O9qkmjo8rzQ7zptUOju4BTvxhhM6cXvHOjdBzjkavpU6DAuROYr9YToV/0w5</Stream>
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
